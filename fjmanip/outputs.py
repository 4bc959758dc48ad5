"""Outputs y = α x + ẋ (eq. (6)) of a flexible-joint arm, measured on the link side.

An output maps the link state (q, q̇) to a "position" x ∈ R^m, its rate ẋ = J_y(q) q̇
and the output Jacobian J_y (m × n) used by the slow control law τ_s = J_yᵀ u (20).
The paper's output is the end-effector Cartesian position with α = 0.5
(:class:`TaskSpaceOutput` with components ``("x", "y")``); a joint-space output x = q
suits any arm. The controllers need a square system: m must equal the number of
actuated joints n.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .errors import DimensionError, ParameterError
from .link_model import LinkModel

__all__ = ["JointSpaceOutput", "Output", "OutputSample", "TaskSpaceOutput"]

_COMPONENTS = {"x": 0, "y": 1, "z": 2, "rx": 3, "ry": 4, "rz": 5}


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

    Parameters
    ----------
    alpha : float
        The scaling gain α of eq. (6), 1/s, > 0.
    """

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
        self, link: LinkModel, q: NDArray[np.float64], dq: NDArray[np.float64]
    ) -> OutputSample:
        """Evaluate x, ẋ and J_y at (q, q̇)."""

    def position(self, link: LinkModel, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The position part x(q), shape (m,)."""
        return self.evaluate(link, q, np.zeros(link.n)).x

    def y(self, sample: OutputSample) -> NDArray[np.float64]:
        """Y = α x + ẋ of eq. (6)."""
        return self.alpha * sample.x + sample.xdot

    def check_square(self, link: LinkModel) -> None:
        """Raise :class:`DimensionError` unless m equals the number of joints."""
        if self.dim != link.n:
            raise DimensionError(
                f"output {self.describe()}",
                f"m = {link.n} (the robot {link.name!r} has {link.n} actuated joints)",
                f"m = {self.dim}",
                "the composite controllers need a square system; choose as many output "
                "components as actuated joints, lock joints with "
                "load_robot(..., actuated_joints=[...]), or use JointSpaceOutput()",
            )

    def describe(self) -> dict[str, object]:
        """A JSON-serialisable description."""
        return {"type": type(self).__name__, "alpha": self.alpha}


class TaskSpaceOutput(Output):
    """Cartesian components of a frame's pose (eqs. (3)–(6)), any subset of six.

    Position components ``"x"``, ``"y"``, ``"z"`` are the world coordinates of the frame
    origin (m). Orientation components ``"rx"``, ``"ry"``, ``"rz"`` are the entries of the
    rotation vector φ = log(R_refᵀ R(q)) ∈ so(3) (rad), the SO(3) logarithm of the frame's
    rotation relative to ``reference_rotation``, with the exact rate
    φ̇ = Jlog(R_refᵀ R) Rᵀ ω (Pinocchio's ``Jlog3``), so orientation is handled on SO(3)
    rather than with Euler angles. The chart is valid while the rotation from the reference
    stays below π; for a planar arm, ``"rz"`` is the link-chain angle θ − θ_ref.

    Parameters
    ----------
    components : sequence of str, optional
        Components among ``x, y, z, rx, ry, rz``; ``("x", "y")`` (the paper's planar
        output) by default. Planar (x, y, θ) is ``("x", "y", "rz")``; the full pose is
        ``("x", "y", "z", "rx", "ry", "rz")``.
    frame : str, optional
        The frame; the robot's end effector by default.
    alpha : float, optional
        Scaling gain α of eq. (6), 1/s.
    reference_rotation : array_like, optional
        R_ref, shape (3, 3), a rotation matrix; identity by default.
    """

    def __init__(
        self,
        components: Sequence[str] = ("x", "y"),
        frame: str | None = None,
        alpha: float = 0.5,
        reference_rotation: NDArray[np.float64] | None = None,
    ) -> None:
        super().__init__(alpha)
        comps = tuple(components)
        bad = [c for c in comps if c not in _COMPONENTS]
        if bad or not comps or len(set(comps)) != len(comps):
            raise ParameterError(
                "components", comps, f"distinct names among {', '.join(_COMPONENTS)}"
            )
        self.components = comps
        self.frame = frame
        self._rows = np.array([_COMPONENTS[c] for c in comps])
        r0 = int(self._rows[0])
        contiguous = bool(np.all(self._rows == np.arange(r0, r0 + len(comps))))
        self._sel: slice | NDArray[np.int_] = (
            slice(r0, r0 + len(comps)) if contiguous else self._rows
        )
        self._has_rot = bool(np.any(self._rows >= 3))
        R = np.eye(3) if reference_rotation is None else np.asarray(reference_rotation, float)
        if (
            R.shape != (3, 3)
            or not np.allclose(R.T @ R, np.eye(3), atol=1e-9)
            or (np.linalg.det(R) < 0)
        ):
            raise ParameterError("reference_rotation", R.tolist(), "a 3 x 3 rotation matrix")
        self.reference_rotation = R

    @property
    def dim(self) -> int:
        """Number of components."""
        return len(self.components)

    @property
    def labels(self) -> list[str]:
        """Component labels with units."""
        return [f"{c} ({'rad' if c.startswith('r') else 'm'})" for c in self.components]

    def evaluate(
        self, link: LinkModel, q: NDArray[np.float64], dq: NDArray[np.float64]
    ) -> OutputSample:
        """x, ẋ and J_y of the selected components at (q, q̇)."""
        pos, rot, jac = link.frame_jacobian(q, self.frame)
        if not self._has_rot:
            J = jac[self._sel]
            return OutputSample(pos[self._sel], J @ dq, J, pos)
        Re = self.reference_rotation.T @ rot
        phi = pin.log3(Re)
        Jrot = pin.Jlog3(Re) @ rot.T @ jac[3:]
        full_x = np.concatenate([pos, phi])
        full_J = np.vstack([jac[:3], Jrot])
        J = full_J[self._rows]
        return OutputSample(full_x[self._rows], J @ dq, J, pos)

    def describe(self) -> dict[str, object]:
        """Components, frame, α and the reference rotation."""
        return {
            **super().describe(),
            "components": list(self.components),
            "frame": self.frame,
            "reference_rotation": self.reference_rotation.tolist(),
        }


class JointSpaceOutput(Output):
    """Joint-space output x = q, ẋ = q̇, J_y = I (square for every arm).

    Parameters
    ----------
    alpha : float, optional
        Scaling gain α of eq. (6), 1/s.
    """

    def __init__(self, alpha: float = 0.5, n: int | None = None) -> None:
        super().__init__(alpha)
        self._n = n

    @property
    def dim(self) -> int:
        """Number of joints (set when first bound to a robot)."""
        if self._n is None:
            raise ParameterError("JointSpaceOutput.n", None, "known: call bind(link) first")
        return self._n

    def bind(self, link: LinkModel) -> JointSpaceOutput:
        """Fix the dimension to the robot's joint count."""
        self._n = link.n
        return self

    @property
    def labels(self) -> list[str]:
        """Joint labels in radians."""
        return [f"q{i + 1} (rad)" for i in range(self.dim)]

    def evaluate(
        self, link: LinkModel, q: NDArray[np.float64], dq: NDArray[np.float64]
    ) -> OutputSample:
        """X = q, ẋ = q̇, J_y = I."""
        return OutputSample(np.array(q), np.array(dq), np.eye(link.n), link.frame_position(q))

    def check_square(self, link: LinkModel) -> None:
        """Always square once bound."""
        if self._n is None:
            self.bind(link)
        super().check_square(link)
