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
from .base import FlexibleJointPlant

__all__ = ["fastest_mode", "linearize"]


def linearize(
    plant: FlexibleJointPlant, z: ArrayLike, tau: ArrayLike | None = None, step: float = 1e-6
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

    Returns
    -------
    A : numpy.ndarray
        ∂ż/∂z, shape (4n, 4n).
    B : numpy.ndarray
        ∂ż/∂τ, shape (4n, n).
    """
    n = plant.n
    if np.shape(z) == (4 * n,):
        z0 = as_vector("state", z, 4 * n)  # (on a free base: the joint part of its state)
    else:
        z0 = plant.check_state(z)[: 4 * n]  # free-floating: the zero-momentum joint dynamics
    t0 = np.zeros(n) if tau is None else as_vector("tau", tau, n)
    if not (np.isfinite(step) and step > 0):
        raise ParameterError("step", step, "finite and > 0")

    def column(f: Any, x: NDArray[np.float64], i: int) -> NDArray[np.float64]:
        h = step * max(1.0, abs(x[i]))
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        return (f(xp) - f(xm)) / (2.0 * h)

    A = np.column_stack([column(lambda x: plant.rhs(x, t0), z0, i) for i in range(4 * n)])
    B = np.column_stack([column(lambda u: plant.rhs(z0, u), t0, i) for i in range(n)])
    return A, B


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
    With backlash the transmission is linearised in contact: each joint's motor angle
    is moved by twice its gap, away from zero deflection, so the spring's stiffness (not
    the gap's zero) sets the mode — the one the step size has to resolve when the
    flanks meet.
    """
    b = np.asarray(plant.motor.backlash, float)
    if np.any(b > 0):
        n = plant.n
        zc = np.array(z, dtype=float)
        defl = zc[n : 2 * n] - zc[:n]
        zc[n : 2 * n] += 2.0 * b * np.where(defl < 0.0, -1.0, 1.0)
        z = zc
    A, _ = linearize(plant, z)
    return float(np.abs(np.linalg.eigvals(A)).max())
