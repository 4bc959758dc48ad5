"""The output family's base: y = α x + ẋ (eq. (6)) of a flexible-joint arm.

An output maps the link state (q, q̇) to a "position" x ∈ R^m, its rate ẋ = J_y(q) q̇
and the output Jacobian J_y (m × n) used by the slow control law τ_s = J_yᵀ u (20).
Members: :class:`~fjmanip.outputs.task_space.TaskSpaceOutput` (components of a frame's
pose; the paper's is its planar end-effector position) and
:class:`~fjmanip.outputs.joint_space.JointSpaceOutput` (x = q, square on any arm). The
controllers need a square system: m must equal the number of actuated joints n.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..errors import DimensionError, ParameterError
from ..robot.link_model import Kinematics, LinkModel

__all__ = ["DEFAULT_ALPHA", "Output", "OutputSample"]

#: The default α of eq. (6), 1/s: x then settles on y with a 1 s time constant (the zero
#: dynamics ẋ = −α x + y of eq. (34)). Generic; the paper's arm uses its own 0.5 1/s.
DEFAULT_ALPHA = 1.0


class OutputSample(NamedTuple):
    """An output evaluated at one state (an immutable named tuple).

    Attributes
    ----------
    x : numpy.ndarray
        Position part, shape (m,).
    xdot : numpy.ndarray
        Its rate J_y q̇, shape (m,).
    jacobian : numpy.ndarray
        J_y(q), shape (m, n).
    ee_position : numpy.ndarray
        End-effector origin in the world, shape (3,), m (for paths and figures).
    """

    x: NDArray[np.float64]
    xdot: NDArray[np.float64]
    jacobian: NDArray[np.float64]
    ee_position: NDArray[np.float64]


class Output(ABC):
    """Family interface of outputs y = α x + ẋ.

    A new output is a subclass implementing :attr:`dim`, :attr:`labels` and
    :meth:`evaluate` (x, ẋ, J_y and the end-effector position at (q, q̇)).

    Parameters
    ----------
    alpha : float
        The scaling gain α of eq. (6), 1/s, > 0.
    """

    #: Whether J_y is the identity at every configuration (no singularity to look for).
    identity_jacobian: ClassVar[bool] = False

    def __init__(self, alpha: float) -> None:
        if not (np.isfinite(alpha) and alpha > 0):
            raise ParameterError("alpha", alpha, "finite and > 0 (eq. (6))")
        self.alpha = float(alpha)

    @property
    @abstractmethod
    def dim(self) -> int:
        """Output dimension m."""

    @property
    @abstractmethod
    def labels(self) -> list[str]:
        """A label per component, with units, e.g. ``["x (m)", "y (m)"]``."""

    @abstractmethod
    def evaluate(
        self, link: Kinematics, q: NDArray[np.float64], dq: NDArray[np.float64]
    ) -> OutputSample:
        """Evaluate x, ẋ and J_y at (q, q̇).

        Parameters
        ----------
        link : LinkModel
            The arm.
        q, dq : numpy.ndarray
            Link angles (rad) and rates (rad/s), shape (n,).
        """

    def position(self, link: LinkModel, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The position part x(q), shape (m,).

        Parameters
        ----------
        link : LinkModel
            The arm.
        q : numpy.ndarray
            Link angles, shape (n,), rad.
        """
        return self.evaluate(link, q, np.zeros(link.n)).x

    def y(self, sample: OutputSample) -> NDArray[np.float64]:
        """Y = α x + ẋ of eq. (6).

        Parameters
        ----------
        sample : OutputSample
            An evaluated output.
        """
        return self.alpha * sample.x + sample.xdot

    def check_square(self, link: LinkModel) -> None:
        """Raise :class:`DimensionError` unless m equals the number of joints.

        Parameters
        ----------
        link : LinkModel
            The arm.
        """
        if self.dim != link.n:
            try:
                what = ", ".join(self.labels)
            except ParameterError:  # pragma: no cover - a bound output has labels
                what = type(self).__name__
            raise DimensionError(
                f"the output ({what})",
                f"m = {link.n} (the robot {link.name!r} has {link.n} actuated joints: "
                f"{', '.join(link.joint_names)})",
                f"m = {self.dim}",
                "the composite controllers need a square system; choose as many output "
                "components as actuated joints (--output task:...), lock joints or keep only "
                "some (--lock, --keep, --chain; load_robot(lock=..., actuated_joints=...) in "
                "Python), or use the joint-space output (--output joint)",
            )

    def describe(self) -> dict[str, object]:
        """A JSON-serialisable description: type, α and the component labels."""
        try:
            labels: list[str] | None = self.labels
        except ParameterError:  # a JointSpaceOutput not yet bound to an arm
            labels = None
        return {"type": type(self).__name__, "alpha": self.alpha, "labels": labels}
