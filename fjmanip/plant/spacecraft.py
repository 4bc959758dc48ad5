"""The spacecraft a free-floating arm is mounted on: mass, inertia, mounting pose.

The paper's arm sits on "a stabilized platform"; its conclusion names the next step, a
flexible-joint manipulator on a free-floating platform. :class:`Spacecraft` holds the
platform's rigid-body parameters (validated once, here); the free-floating plant
(:mod:`fjmanip.plant.floating`) puts it at the root of the arm's tree on a 6-D free joint.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import as_matrix, as_vector, readonly
from ..errors import ParameterError
from ..robot.link_model import LinkModel, reach

__all__ = [
    "BASE_MODES",
    "DEFAULT_MASS_RATIO",
    "Spacecraft",
    "parse_base",
    "representative_spacecraft",
]

#: The base choices :func:`parse_base` reads (``"free-floating:MASS"`` sets the mass, kg).
BASE_MODES = ("fixed", "free-floating")

#: Spacecraft mass / arm mass of the bundled representative platform.
DEFAULT_MASS_RATIO = 10.0


@dataclass(frozen=True, init=False)
class Spacecraft:
    """A rigid spacecraft body: the base of a free-floating arm.

    Parameters
    ----------
    mass : float
        Mass, kg (> 0).
    inertia : array_like
        Rotational inertia about the centre of mass in the body frame, shape (3, 3),
        kg·m²; symmetric positive definite and physically consistent (each principal
        moment at most the sum of the other two).
    mounting_position : array_like, optional
        Where the arm's root frame sits in the body frame (origin at the centre of
        mass), shape (3,), m. Zero by default.
    mounting_rotation : array_like, optional
        Orientation of the arm's root frame in the body frame, shape (3, 3); identity by
        default.
    name : str, optional
        A label for results.
    """

    mass: float
    inertia: NDArray[np.float64]
    mounting_position: NDArray[np.float64]
    mounting_rotation: NDArray[np.float64]
    name: str = field(default="spacecraft")

    def __init__(
        self,
        mass: float,
        inertia: ArrayLike,
        mounting_position: ArrayLike = (0.0, 0.0, 0.0),
        mounting_rotation: ArrayLike | None = None,
        name: str = "spacecraft",
    ) -> None:
        if not (np.isfinite(mass) and mass > 0):
            raise ParameterError("spacecraft mass", mass, "finite and > 0 (kg)")
        inertia_m = as_matrix("spacecraft inertia", inertia, (3, 3))
        if not np.allclose(inertia_m, inertia_m.T, rtol=0, atol=1e-12 * np.abs(inertia_m).max()):
            raise ParameterError("spacecraft inertia", inertia_m.tolist(), "a symmetric matrix")
        moments = np.linalg.eigvalsh(inertia_m)
        if moments[0] <= 0 or moments[2] > moments[0] + moments[1] + 1e-9 * moments[2]:
            raise ParameterError(
                "spacecraft inertia",
                inertia_m.tolist(),
                "positive definite with each principal moment at most the sum of the other "
                f"two (a rigid body's); its principal moments are {moments.tolist()} kg m^2",
            )
        rot = np.eye(3) if mounting_rotation is None else as_matrix(
            "mounting_rotation", mounting_rotation, (3, 3)
        )  # fmt: skip
        if not (np.allclose(rot.T @ rot, np.eye(3), atol=1e-9) and np.linalg.det(rot) > 0):
            raise ParameterError("mounting_rotation", rot.tolist(), "a rotation matrix")
        object.__setattr__(self, "mass", float(mass))
        object.__setattr__(self, "inertia", readonly(inertia_m.copy()))
        pos = as_vector("mounting_position", mounting_position, 3)
        object.__setattr__(self, "mounting_position", readonly(pos.copy()))
        object.__setattr__(self, "mounting_rotation", readonly(np.array(rot, float)))
        object.__setattr__(self, "name", str(name))

    @property
    def mounting(self) -> pin.SE3:
        """The arm's root frame in the body frame (a new ``pinocchio.SE3``)."""
        return pin.SE3(np.array(self.mounting_rotation), np.array(self.mounting_position))

    @property
    def body_inertia(self) -> pin.Inertia:
        """The body's spatial inertia about its frame (the centre of mass)."""
        return pin.Inertia(self.mass, np.zeros(3), np.array(self.inertia))

    def scaled(self, factor: float) -> Spacecraft:
        """The same body with mass and inertia multiplied by ``factor`` (same shape).

        Parameters
        ----------
        factor : float
            Scale (> 0).
        """
        if not (np.isfinite(factor) and factor > 0):
            raise ParameterError("factor", factor, "finite and > 0")
        return Spacecraft(
            self.mass * factor, self.inertia * factor, self.mounting_position,
            self.mounting_rotation, self.name,
        )  # fmt: skip

    def describe(self) -> dict[str, Any]:
        """JSON-serialisable parameters."""
        return {
            "name": self.name,
            "mass": self.mass,
            "inertia": self.inertia.tolist(),
            "mounting_position": self.mounting_position.tolist(),
            "mounting_rotation": self.mounting_rotation.tolist(),
        }


def representative_spacecraft(link: LinkModel, mass: float | None = None) -> Spacecraft:
    """A uniform cube of ``DEFAULT_MASS_RATIO`` times the arm's mass, the arm on a face.

    The cube's side is a third of the arm's reach (at least 0.5 m), its inertia that of a
    uniform cube, m s²/6 about each axis; the arm's root sits at the centre of the +x face,
    root frame aligned with the body, so a planar arm moves in a plane through the centre
    of mass.

    Parameters
    ----------
    link : LinkModel
        The arm.
    mass : float, optional
        The spacecraft's mass, kg; ``DEFAULT_MASS_RATIO`` × the arm's mass by default.
    """
    arm_mass = float(sum(inertia.mass for inertia in link.model.inertias))
    m = DEFAULT_MASS_RATIO * arm_mass if mass is None else float(mass)
    side = max(0.5, reach(link) / 3.0)
    return Spacecraft(m, np.eye(3) * m * side**2 / 6.0, (side / 2.0, 0.0, 0.0), name="cube")


def parse_base(base: str | Spacecraft | None, link: LinkModel) -> Spacecraft | None:
    """The spacecraft a base choice names, or ``None`` for a fixed base.

    Parameters
    ----------
    base : str, Spacecraft or None
        ``None`` or ``"fixed"``: the arm on a stabilised platform (the paper's case);
        ``"free-floating"``: :func:`representative_spacecraft`; ``"free-floating:MASS"``:
        the same cube with MASS kg; or a :class:`Spacecraft`.
    link : LinkModel
        The arm (for the representative spacecraft).
    """
    if base is None or isinstance(base, Spacecraft):
        return base
    if not isinstance(base, str):
        raise ParameterError("base", base, "'fixed', 'free-floating[:MASS]' or a Spacecraft")
    mode, _, mass = base.partition(":")
    if mode == "fixed" and not mass:
        return None
    if mode != "free-floating":
        raise ParameterError("base", base, "'fixed', 'free-floating' or 'free-floating:MASS'")
    if not mass:
        return representative_spacecraft(link)
    try:
        value = float(mass)
    except ValueError:
        raise ParameterError("base", base, "'free-floating:MASS' with MASS in kg, e.g. "
                             "'free-floating:300'") from None  # fmt: skip
    return representative_spacecraft(link, value)
