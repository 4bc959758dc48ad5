"""Linearisation of a flexible-joint plant at a state, and its python-control form.

ż = f(z, τ) ≈ f(z₀, τ₀) + A (z − z₀) + B (τ − τ₀), with A = ∂f/∂z (4n × 4n) and B = ∂f/∂τ
(4n × n) by central differences of the plant's reference dynamics (:meth:`rhs`), on the
state z = [q, q_m, q̇, q̇_m].
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from .._optional import optional_import
from ..errors import ParameterError
from ..plant.base import FlexibleJointPlant

__all__ = ["linearize", "plant_to_control"]


def linearize(
    plant: FlexibleJointPlant, z: ArrayLike, tau: ArrayLike | None = None, step: float = 1e-6
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(A, B) of the plant at (z, τ) by central differences.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    z : array_like
        The state [q, q_m, q̇, q̇_m], shape (4n,).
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
    z0 = plant.check_state(z)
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


def plant_to_control(plant: FlexibleJointPlant, z: ArrayLike, tau: ArrayLike | None = None) -> Any:
    """The linearised plant as python-control's ``StateSpace`` (optional extra ``control``).

    States z = [q, q_m, q̇, q̇_m], inputs τ, outputs the full state (C = I, D = 0), with
    named signals (``q_<joint>``, ``tau_<joint>``, ...).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    z : array_like
        The state, shape (4n,).
    tau : array_like, optional
        The motor torque, shape (n,), N·m; zero by default.
    """
    ct = optional_import("control", "control")
    A, B = linearize(plant, z, tau)
    names = [f"{p}_{j}" for p in ("q", "qm", "dq", "dqm") for j in plant.link.joint_names]
    return ct.ss(
        A,
        B,
        np.eye(A.shape[0]),
        np.zeros(B.shape),
        states=names,
        outputs=names,
        inputs=[f"tau_{j}" for j in plant.link.joint_names],
        name=f"{plant.name or plant.link.name} linearised",
    )
