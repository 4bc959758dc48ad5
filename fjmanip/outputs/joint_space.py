"""The joint-space output x = q: square on every arm."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..robot.link_model import PRISMATIC_JOINTS, Kinematics, LinkModel
from .base import DEFAULT_ALPHA, Output, OutputSample

__all__ = ["JointSpaceOutput"]


class JointSpaceOutput(Output):
    """Joint-space output x = q, ẋ = q̇, J_y = I (square for every arm).

    Parameters
    ----------
    alpha : float, optional
        Scaling gain α of eq. (6), 1/s (:data:`~fjmanip.outputs.base.DEFAULT_ALPHA`).
    n : int, optional
        Number of joints; set from the robot by :meth:`bind` when not given.
    """

    identity_jacobian = True

    def __init__(self, alpha: float = DEFAULT_ALPHA, n: int | None = None) -> None:
        super().__init__(alpha)
        self._n = n
        self._units: list[str] | None = None

    @property
    def dim(self) -> int:
        """Number of joints (set when first bound to a robot)."""
        if self._n is None:
            raise ParameterError("JointSpaceOutput.n", None, "known: call bind(link) first")
        return self._n

    def bind(self, link: LinkModel) -> JointSpaceOutput:
        """Fix the dimension to the robot's joint count.

        Parameters
        ----------
        link : LinkModel
            The arm.
        """
        self._n = link.n
        self._units = ["m" if t in PRISMATIC_JOINTS else "rad" for t in link.joint_types]
        return self

    @property
    def labels(self) -> list[str]:
        """Joint labels with their units: rad for a revolute joint, m for a prismatic one."""
        units = self._units or ["rad"] * self.dim
        return [f"q{i + 1} ({u})" for i, u in enumerate(units)]

    def evaluate(
        self, link: Kinematics, q: NDArray[np.float64], dq: NDArray[np.float64]
    ) -> OutputSample:
        """X = q, ẋ = q̇, J_y = I."""
        return OutputSample(np.array(q), np.array(dq), np.eye(link.n), link.frame_position(q))

    def check_square(self, link: LinkModel) -> None:
        """Always square once bound."""
        if self._n is None:
            self.bind(link)
        super().check_square(link)
