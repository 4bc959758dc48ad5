"""Fixed-step integration of the plant between control samples.

The controller holds τ constant over each control period (zero-order hold), so the
plant is integrated over one period with τ fixed by ``substeps`` classical RK4 steps
(global error O(h⁴), h = dt / substeps; one step per 1 ms sample by default).
Adaptive integrators would restart at every sample and lose to fixed-step RK4 here.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .errors import ParameterError

if TYPE_CHECKING:
    from .plant import FlexibleJointPlant

__all__ = ["BACKENDS", "RK4Stepper", "Stepper", "make_stepper", "rk4_step", "rk4_steps"]

#: Stepper implementations :func:`make_stepper` chooses from.
BACKENDS: tuple[str, ...] = ("auto", "native", "numpy")

Rhs = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]


def rk4_step(
    f: Rhs, x: NDArray[np.float64], u: NDArray[np.float64], h: float
) -> NDArray[np.float64]:
    """One classical Runge–Kutta step of ẋ = f(x, u) with u held, step h (s)."""
    k1 = f(x, u)
    k2 = f(x + (0.5 * h) * k1, u)
    k3 = f(x + (0.5 * h) * k2, u)
    k4 = f(x + h * k3, u)
    return x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


def rk4_steps(
    f: Rhs, x: NDArray[np.float64], u: NDArray[np.float64], dt: float, substeps: int
) -> NDArray[np.float64]:
    """Integrate over ``dt`` (s) with ``substeps`` RK4 steps, u held (zero-order hold)."""
    h = dt / substeps
    for _ in range(substeps):
        x = rk4_step(f, x, u, h)
    return x


class Stepper(ABC):
    """Family base of the plant steppers: one control period with τ held.

    Steppers work on the state in the order z = [q, q_m, q̇, q̇_m] (positions, then
    velocities); :meth:`to_z` and :meth:`from_z` convert from and to the plant's
    [q, q̇, q_m, q̇_m].

    Parameters
    ----------
    n : int
        Number of joints.
    dt : float
        Control period, s.
    substeps : int
        RK4 steps per period (step h = dt / substeps).
    """

    #: The ``backend`` name :func:`make_stepper` knows this stepper by.
    backend: str = ""

    def __init__(self, n: int, dt: float, substeps: int) -> None:
        self.n = n
        self.h = dt / substeps
        self.substeps = int(substeps)
        r = np.arange(n)
        self._perm = np.concatenate([r, r + 2 * n, r + n, r + 3 * n])
        self._inv = np.argsort(self._perm)

    def to_z(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Plant state [q, q̇, q_m, q̇_m] → stepper order z = [q, q_m, q̇, q̇_m]."""
        return x[self._perm]

    def from_z(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Stepper order z = [q, q_m, q̇, q̇_m] → plant state [q, q̇, q_m, q̇_m]."""
        return z[self._inv]

    def step(self, x: NDArray[np.float64], tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """Advance the state x = [q, q̇, q_m, q̇_m] by one period with τ held; new array."""
        return self.from_z(self.step_z(self.to_z(x), tau))

    @abstractmethod
    def step_z(self, z: NDArray[np.float64], tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """Advance z = [q, q_m, q̇, q̇_m] by one period with τ held; new array."""


def make_stepper(
    plant: FlexibleJointPlant, dt: float, substeps: int, backend: str = "auto"
) -> Stepper:
    """The plant's RK4 stepper: compiled or NumPy (the same method and trajectory).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    dt : float
        Control period, s.
    substeps : int
        RK4 steps per period.
    backend : {"auto", "native", "numpy"}, optional
        ``"native"``: :class:`fjmanip.native.NativeStepper` (an error if it was not built
        or the plant uses a stiffness or friction model it does not implement);
        ``"numpy"``: :class:`RK4Stepper`; ``"auto"`` (default): native when it can run
        the plant, else NumPy.
    """
    # fjmanip.native imports this module, so it is imported at call time
    from .native import NativeStepper, native_available, native_unsupported_reason

    if backend not in BACKENDS:
        raise ParameterError("backend", backend, f"one of {', '.join(BACKENDS)}")
    if backend == "native" or (
        backend == "auto" and native_available() and native_unsupported_reason(plant) is None
    ):
        return NativeStepper(plant, dt, substeps)
    return RK4Stepper(plant, dt, substeps)


class RK4Stepper(Stepper):
    """Classical RK4 for the plant's second-order form, without per-step allocation.

    The same method as :func:`rk4_steps` on ẋ = f(x, τ) (identical stages and weights),
    written on p = [q; q_m], v = [q̇; q̇_m] so that the position stages need no
    derivative evaluation: k_p = v. Results agree with :func:`rk4_steps` to rounding.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    dt : float
        Control period, s.
    substeps : int
        RK4 steps per period.
    """

    backend = "numpy"

    def __init__(self, plant: FlexibleJointPlant, dt: float, substeps: int) -> None:
        super().__init__(plant.n, dt, substeps)
        n = plant.n
        self._zs = np.empty(4 * n)  # the stage state the kernel reads
        self._acc = plant.acceleration_kernel(self._zs)
        self._K = np.empty((4, 4 * n))  # stage derivatives [v; a], one row per stage
        self._w6 = np.array([1.0, 2.0, 2.0, 1.0]) * (self.h / 6.0)
        k0, k1, k2, k3 = self._K
        h, hh, n2 = self.h, 0.5 * self.h, 2 * n
        # (row, its acceleration part, coefficient of the next stage state)
        self._stages = ((k0, k0[n2:], hh), (k1, k1[n2:], hh), (k2, k2[n2:], h))
        self._k3, self._a3 = k3, k3[n2:]

    def step_z(self, z: NDArray[np.float64], tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """Advance z = [q, q_m, q̇, q̇_m] by one period with τ held; new array.

        Each stage state is written in place into the buffer the plant's kernel reads;
        stage i's derivative is K[i] = [v_i; a_i] and the step is z + h/6 (K0 + 2 K1 +
        2 K2 + K3), as in :func:`rk4_step`.
        """
        n2 = 2 * self.n
        zs, acc, w6 = self._zs, self._acc, self._w6
        v = zs[n2:]  # the stage's velocities: the position part of its derivative
        mul, add = np.multiply, np.add
        for _ in range(self.substeps):
            zs[:] = z
            for k_i, a_i, c_i in self._stages:  # next stage state z + c_i K[i]
                k_i[:n2] = v
                acc(tau, a_i)
                mul(k_i, c_i, out=zs)
                add(zs, z, out=zs)
            self._k3[:n2] = v
            acc(tau, self._a3)
            z = z + w6 @ self._K
        return z
