"""What the reference-following baselines share: the joint reference of the ideal model.

The ideal model's state [x_rm; ẋ_rm] (eq. (7)) in the output's coordinates, turned into
joint angles and rates by the output's inverse kinematics (damped least squares with the
tolerances below, the same in both engines), and the checks that the ideal model is
second order and the output square.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..errors import DimensionError
from ..outputs.base import Output
from ..outputs.kinematics import inverse_kinematics
from ..plant.base import FlexibleJointPlant
from .base import LoopDimensions, Measurement

__all__ = [
    "IK_DAMPING",
    "IK_MAX_ITER",
    "IK_TOLERANCE",
    "JointReference",
    "require_second_order",
    "require_square_loop",
]

#: The motor PD's inverse kinematics of the commanded path (both engines use these):
#: residual tolerance, initial damping and iterations of the damped least squares.
IK_TOLERANCE, IK_DAMPING, IK_MAX_ITER = 1e-10, 1e-6, 50


def require_second_order(dims: LoopDimensions, who: str) -> None:
    """Refuse a loop whose ideal model is not second order ([x_rm; ẋ_rm], n_m = 2m)."""
    if dims.n_m != 2 * dims.m:
        raise DimensionError(
            f"{who}: ideal-model state",
            f"n_m = 2m = {2 * dims.m} ([x_rm; ẋ_rm])",
            f"n_m = {dims.n_m}",
            "use a second-order ideal model (IdealModel.second_order)",
        )


def require_square_loop(dims: LoopDimensions, who: str) -> None:
    """Refuse a loop without a square output (m = n) and a second-order ideal model.

    Parameters
    ----------
    dims : LoopDimensions
        The sizes of the run.
    who : str
        The controller's name, for the message.
    """
    if dims.m != dims.n or dims.n_m != 2 * dims.m or dims.p_m != 2 * dims.m:
        raise DimensionError(
            f"{who}: loop", f"m = n, n_m = p_m = 2m (n = {dims.n})",
            f"m = {dims.m}, n_m = {dims.n_m}, p_m = {dims.p_m}",
            "a square output and a second-order ideal model",
        )  # fmt: skip


class JointReference:
    """q_d, q̇_d from the ideal model's [x_rm; ẋ_rm] through the output's inverse kinematics.

    Warm-started from the last solution (from the measured q at the first call).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The nominal plant (its link model).
    output : Output
        The output the reference is given in.
    """

    def __init__(self, plant: FlexibleJointPlant, output: Output) -> None:
        self.plant, self.output = plant, output
        self._q: NDArray[np.float64] | None = None

    def reset(self) -> None:
        """Forget the warm start."""
        self._q = None

    def __call__(self, meas: Measurement) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(q_d, q̇_d) at this sample, each shape (n,).

        Parameters
        ----------
        meas : Measurement
            The sample (its x_m, and q for the first warm start).
        """
        m = self.output.dim
        x_rm, v_rm = meas.x_m[:m], meas.x_m[m : 2 * m]
        link = self.plant.link
        seed = meas.q if self._q is None else self._q
        q_d = inverse_kinematics(
            link,
            self.output,
            x_rm,
            q_seed=seed,
            tol=IK_TOLERANCE,
            max_iter=IK_MAX_ITER,
            damping=IK_DAMPING,
        )
        J = self.output.evaluate(link, q_d, np.zeros(link.n)).jacobian
        self._q = q_d
        return q_d, np.asarray(np.linalg.solve(J, v_rm), dtype=float)
