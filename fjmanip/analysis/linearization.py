"""Linearisation of a flexible-joint plant at a state, and its python-control form.

ż = f(z, τ) ≈ f(z₀, τ₀) + A (z − z₀) + B (τ − τ₀), with A = ∂f/∂z (4n × 4n) and B = ∂f/∂τ
(4n × n) by central differences of the plant's reference dynamics (:meth:`rhs`), on the
state z = [q, q_m, q̇, q̇_m].
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._optional import optional_import
from ..plant.base import FlexibleJointPlant
from ..plant.linearization import linearize

__all__ = ["linearize", "plant_to_control"]  # linearize: from fjmanip.plant.linearization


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
