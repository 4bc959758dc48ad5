"""Task-space outputs: any subset of a frame's position and SO(3) orientation."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..errors import ParameterError
from ..robot.link_model import Kinematics
from .base import DEFAULT_ALPHA, Output, OutputSample

__all__ = ["COMPONENTS", "TaskSpaceOutput"]

#: Component names and their row in the frame's [position; rotation vector].
COMPONENTS = {"x": 0, "y": 1, "z": 2, "rx": 3, "ry": 4, "rz": 5}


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
        Components among ``x, y, z, rx, ry, rz``; ``("x", "y")`` (the planar position)
        by default. Planar (x, y, θ) is ``("x", "y", "rz")``; the full pose is
        ``("x", "y", "z", "rx", "ry", "rz")``.
    frame : str, optional
        The frame; the robot's end effector by default.
    alpha : float, optional
        Scaling gain α of eq. (6), 1/s (:data:`~fjmanip.outputs.base.DEFAULT_ALPHA`).
    reference_rotation : array_like, optional
        R_ref, shape (3, 3), a rotation matrix; identity by default.
    """

    def __init__(
        self,
        components: Sequence[str] = ("x", "y"),
        frame: str | None = None,
        alpha: float = DEFAULT_ALPHA,
        reference_rotation: NDArray[np.float64] | None = None,
    ) -> None:
        super().__init__(alpha)
        comps = tuple(components)
        bad = [c for c in comps if c not in COMPONENTS]
        if bad or not comps or len(set(comps)) != len(comps):
            raise ParameterError(
                "components", comps, f"distinct names among {', '.join(COMPONENTS)}"
            )
        self.components = comps
        self.frame = frame
        self._rows = np.array([COMPONENTS[c] for c in comps])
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
    def rows(self) -> NDArray[np.int_]:
        """Index of each component in (x, y, z, rx, ry, rz), shape (m,)."""
        return self._rows.copy()

    @property
    def labels(self) -> list[str]:
        """Component labels with units."""
        return [f"{c} ({'rad' if c.startswith('r') else 'm'})" for c in self.components]

    def evaluate(
        self, link: Kinematics, q: NDArray[np.float64], dq: NDArray[np.float64]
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
