"""Linearisation of a flexible-joint plant at a state: ż ≈ f(z₀, τ₀) + A δz + B δτ.

A = ∂f/∂z (4n × 4n) and B = ∂f/∂τ (4n × n) by central differences of the plant's
reference dynamics (:meth:`~fjmanip.plant.FlexibleJointPlant.rhs`), on the state
z = [q, q_m, q̇, q̇_m]; :func:`fastest_mode` is the largest |λ(A)|, which sets the
integration step a fixed-step method needs.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import ParameterError
from ..motor.stateful import AUTO_SPEED, driving_rate
from .base import FlexibleJointPlant

__all__ = [
    "LIGHT_DAMPING",
    "fastest_mode",
    "fastest_oscillation",
    "internal_rate",
    "lightly_damped",
    "linearize",
]

#: A mode is one a control loop has to act on when its damping ratio is below this (or it
#: grows): a resonance. A faster, better damped mode (a friction's slope at rest, a
#: damper's) decays by itself, whatever the control rate.
LIGHT_DAMPING = 0.5


def linearize(
    plant: FlexibleJointPlant,
    z: ArrayLike,
    tau: ArrayLike | None = None,
    step: float = 1e-6,
    internal: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(A, B) of the plant at (z, τ) by central differences.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    z : array_like
        The state [q, q_m, q̇, q̇_m], shape (4n,); on a free-floating base also its full
        state (4n + 13,), of which the joint part is used (the base follows from zero
        momentum).
    tau : array_like, optional
        The motor torque, shape (n,), N·m; zero by default.
    step : float, optional
        Relative difference step (scaled by max(1, |z_i|)); the error is O(step²).
    internal : bool, optional
        On a fixed base with stateful drive elements, linearise the whole state, their
        internal states included ((4n + internal)²); by default the joint part, with the
        internal states held at their values in z (zero when z is the joint part).

    Returns
    -------
    A : numpy.ndarray
        ∂ż/∂z, shape (4n, 4n).
    B : numpy.ndarray
        ∂ż/∂τ, shape (4n, n).
    """
    n = plant.n
    whole = internal and plant.internal_size > 0 and not plant.base.free
    if np.shape(z) == (4 * n,):
        z0 = as_vector("state", z, 4 * n)  # (on a free base: the joint part of its state)
        zfull = plant.initial_state(z0[:n], z0[2 * n : 3 * n], z0[n : 2 * n], z0[3 * n :])
    else:
        zfull = plant.check_state(z)
        z0 = zfull[: 4 * n]  # free-floating: the zero-momentum joint dynamics
    size = plant.state_size if whole else 4 * n
    t0 = np.zeros(n) if tau is None else as_vector("tau", tau, n)
    if not (np.isfinite(step) and step > 0):
        raise ParameterError("step", step, "finite and > 0")

    def column(f: Any, x: NDArray[np.float64], i: int) -> NDArray[np.float64]:
        h = step * max(1.0, abs(x[i]))
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        return (f(xp) - f(xm)) / (2.0 * h)

    if whole:
        x0 = zfull

        def f(x: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
            return plant.rhs(x, u)
    elif plant.internal_size and not plant.base.free:
        x0 = z0

        def f(x: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
            full = zfull.copy()
            full[: 4 * n] = x
            return plant.rhs(full, u)[: 4 * n]
    else:
        x0 = z0

        def f(x: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
            return plant.rhs(x, u)

    A = np.column_stack([column(lambda x: f(x, t0), x0, i) for i in range(size)])
    B = np.column_stack([column(lambda u: f(x0, u), t0, i) for i in range(n)])
    return A, B


def _contact(plant: FlexibleJointPlant, z: ArrayLike) -> ArrayLike:
    """The state z with each backlash gap closed (fastest_mode's Notes)."""
    b = np.asarray(plant.motor.backlash, float)
    if np.any(b > 0):
        n = plant.n
        zc = np.array(z, dtype=float)
        defl = zc[n : 2 * n] - zc[:n]
        zc[n : 2 * n] += 2.0 * b * np.where(defl < 0.0, -1.0, 1.0)
        return zc
    return z


def _eigenvalues(plant: FlexibleJointPlant, z: ArrayLike) -> NDArray[np.complex128]:
    A, _ = linearize(plant, _contact(plant, z), internal=True)
    return np.asarray(np.linalg.eigvals(A), complex)


def fastest_mode(plant: FlexibleJointPlant, z: ArrayLike) -> float:
    """Max |λ(A)| of the unforced plant linearised at z, rad/s.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    z : array_like
        The state, shape (4n,).

    Notes
    -----
    With stateful drive elements (LuGre, hysteresis) the linearisation takes in their
    states, and the result is at least their own fastest rate at the speed the rule
    assumes (:func:`internal_rate`).

    With backlash the transmission is linearised in contact: each joint's motor angle
    is moved by twice its gap, away from zero deflection, so the spring's stiffness (not
    the gap's zero) sets the mode — the one the step size has to resolve when the
    flanks meet.
    """
    lam = float(np.abs(_eigenvalues(plant, z)).max())
    if plant.internal_size:  # the state equations' own rates, stiffer with speed
        zv = plant.check_state(z) if np.shape(z) != (4 * plant.n,) else np.asarray(z, float)
        lam = max(lam, internal_rate(plant, zv))
    return lam


def fastest_oscillation(plant: FlexibleJointPlant, z: ArrayLike) -> float:
    """Max |λ(A)| over the modes with damping ratio below :data:`LIGHT_DAMPING`, rad/s.

    The modes a control loop must be fast enough for (resonances, growing modes); 0 when
    every mode is better damped. Linearised as :func:`fastest_mode` is (gaps closed).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    z : array_like
        The state, shape (4n,).
    """
    lam = _eigenvalues(plant, z)
    light = lightly_damped(lam)
    return float(np.abs(lam)[light].max()) if np.any(light) else 0.0


def lightly_damped(lam: NDArray[np.complex128]) -> NDArray[np.bool_]:
    """Which eigenvalues are modes a loop must act on: damping ratio below :data:`LIGHT_DAMPING`.

    Growing and undamped modes included (−Re λ < ζ |λ|).

    Parameters
    ----------
    lam : numpy.ndarray
        Eigenvalues, complex, any shape.
    """
    mag = np.abs(lam)
    return np.asarray((lam.real >= 0.0) | (-lam.real < LIGHT_DAMPING * np.maximum(mag, 1e-300)))


def internal_rate(plant: FlexibleJointPlant, z: NDArray[np.float64]) -> float:
    """The fastest rate of the drive's internal states, 1/s: max |∂ẇ/∂w|.

    Each stateful element's rate (:meth:`~fjmanip.motor.stateful.StatefulElement.
    fastest_rate`) at its driving rate in z or at
    :data:`~fjmanip.motor.stateful.AUTO_SPEED`, whichever is faster.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    z : numpy.ndarray
        The state (or its joint part, shape (4n,)).
    """
    n = plant.n
    dq, dqm = z[2 * n : 3 * n], z[3 * n : 4 * n]
    out = 0.0
    for side, element in plant.motor.stateful_elements():
        v = np.maximum(np.abs(driving_rate(side, dq, dqm)), AUTO_SPEED)
        out = max(out, float(np.max(element.fastest_rate(v))))
    return out
