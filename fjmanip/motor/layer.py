"""The motor layer of a flexible-joint arm: rotors, springs, friction, coupling.

The link model (:mod:`fjmanip.robot.link_model`) holds the rigid links only. This layer
adds what sits on the motor side of each joint spring (eqs. (1)–(2), (A1)–(A2)):

* the rotor inertias J_m (diagonal, kg·m², reflected to the link side: N² times the
  rotor's own, :mod:`fjmanip.motor.gearing`);
* the joint spring, a :class:`~fjmanip.motor.stiffness.StiffnessModel`;
* link-side friction, a :class:`~fjmanip.motor.friction.FrictionModel`;
* the inertial coupling between rotors and links (matrix S of eqs. (A1)–(A2)).

Coupling modes
--------------
``"none"``
    The reduced model (1)–(2): rotors and links interact through the springs only.
``"constant"``
    The Appendix model (A1)–(A2) with a constant coupling matrix S. Rotor j spins
    about joint j's axis on the link that carries it, so its kinetic energy holds the
    cross term J_mj q̇_mj Σ_i (a_i·a_j) q̇_i over the revolute ancestors i of that link,
    giving S_ij = J_mj (a_i · a_j). S is constant only when all joint axes are
    parallel (planar arms); for the paper's arm it is [[0, J_m2], [0, 0]]. Other arms
    are refused with a clear error: use ``"rotor_bodies"``.
``"rotor_bodies"``
    Exact coupled dynamics for any serial arm of revolute joints: each rotor is a
    body (axial inertia J_mj) on the link that carries it, in a 2n-joint Pinocchio
    tree whose ABA gives the full coupled accelerations. The rotors' inertia is then
    part of the link-side inertia as well (the physically consistent variant).

``rotor_on_link_inertia`` (``"constant"`` mode only) adds the rotors' own inertia to
the link inertia matrix, M ← M + S J_m⁻¹ Sᵀ (for the paper's arm: J_m2 added to
M11), which makes ``"constant"`` identical to ``"rotor_bodies"`` on planar arms.
The paper's M(q) is "the link inertia matrix", so the default is ``False``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import positive_vector, readonly
from ..errors import ParameterError
from .friction import FrictionModel, NoFriction
from .hysteresis import HysteresisModel
from .stateful import StatefulElement
from .stiffness import StiffnessModel

__all__ = ["COUPLING_MODES", "CouplingMode", "MotorLayer"]

CouplingMode = Literal["none", "constant", "rotor_bodies"]
COUPLING_MODES: tuple[str, ...] = ("none", "constant", "rotor_bodies")


@dataclass(frozen=True, init=False, eq=False)
class MotorLayer:
    """Motor-side parameters of a flexible-joint arm.

    Parameters
    ----------
    rotor_inertia : array_like
        J_m, per-joint rotor inertia, shape (n,), kg·m², all > 0.
    stiffness : StiffnessModel
        The joint springs.
    friction : FrictionModel, optional
        Link-side friction f(q̇) of eq. (A1); none by default.
    coupling : {"none", "constant", "rotor_bodies"}, optional
        Rotor–link inertial coupling (see the module docstring).
    rotor_on_link_inertia : bool, optional
        With ``coupling="constant"``, add the rotors' inertia to M(q).
    source : str, optional
        Where the parameters came from (a TOML file's path), for messages and metadata.
    damping : array_like, optional
        Transmission damping d, per joint, shape (n,) or scalar, N·m·s/rad, ≥ 0: the
        spring's own damping, a torque d (q̇_m − q̇) carried with the spring torque
        (dissipating d (q̇_m − q̇)², :meth:`~fjmanip.FlexibleJointPlant.dissipation`);
        zero by default (the paper's springs), which leaves every result as it was.
    backlash : array_like, optional
        Half-width b of a dead zone in each transmission, shape (n,) or scalar, rad, ≥ 0:
        no spring torque while |q_m − q| ≤ b, the spring on the excess beyond
        (:mod:`fjmanip.motor.backlash`); zero (none) by default.
    backlash_smoothing : array_like, optional
        Width ε of the smooth dead zone, shape (n,) or scalar, rad, ≥ 0; 0 (default) is
        the exact dead zone.
    motor_friction : FrictionModel, optional
        Motor-side friction f_m(q̇_m) (bearings, brushes, the gear's input side), any
        friction model; J_m q̈_m = τ − L − f_m(q̇_m). None by default.
    hysteresis : HysteresisModel, optional
        A stateful hysteresis torque in parallel with each spring
        (:class:`~fjmanip.motor.hysteresis.DahlHysteresis`); none by default.
    gear_ratio : array_like, optional
        N per joint, shape (n,) or scalar, > 0 (1 by default). Every other parameter is
        link-side (reflected); N converts what the motor side reads and is commanded in:
        the motor encoder reads N q_m (rad), the motor torque is τ / N (N·m)
        (:mod:`fjmanip.motor.gearing` reflects datasheet values, ``[motor] side``).
    joints : sequence of str, optional
        The arm's joints these parameters are for, in order (``[motor] joints``); a plant
        refuses an arm whose actuated joints differ. None (default): any arm of n joints.
    """

    rotor_inertia: NDArray[np.float64]
    stiffness: StiffnessModel
    friction: FrictionModel
    coupling: CouplingMode
    rotor_on_link_inertia: bool
    source: str
    damping: NDArray[np.float64]
    backlash: NDArray[np.float64]
    backlash_smoothing: NDArray[np.float64]
    motor_friction: FrictionModel
    hysteresis: HysteresisModel | None
    gear_ratio: NDArray[np.float64]
    joints: tuple[str, ...] | None

    def __init__(
        self,
        rotor_inertia: ArrayLike,
        stiffness: StiffnessModel,
        friction: FrictionModel | None = None,
        coupling: CouplingMode = "none",
        rotor_on_link_inertia: bool = False,
        source: str = "",
        damping: ArrayLike | None = None,
        backlash: ArrayLike | None = None,
        backlash_smoothing: ArrayLike | None = None,
        motor_friction: FrictionModel | None = None,
        hysteresis: HysteresisModel | None = None,
        gear_ratio: ArrayLike | None = None,
        joints: Sequence[str] | None = None,
    ) -> None:
        jm = readonly(positive_vector("rotor_inertia", rotor_inertia))
        object.__setattr__(self, "rotor_inertia", jm)
        object.__setattr__(self, "joints", _joint_names(joints, jm.shape[0]))
        for name, value in (("damping", damping), ("backlash", backlash),
                            ("backlash_smoothing", backlash_smoothing)):  # fmt: skip
            v = np.zeros(jm.shape[0]) if value is None else value
            object.__setattr__(
                self, name, readonly(positive_vector(name, v, jm.shape[0], strict=False))
            )
        ratio = np.ones(jm.shape[0]) if gear_ratio is None else gear_ratio
        object.__setattr__(
            self, "gear_ratio", readonly(positive_vector("gear_ratio", ratio, jm.shape[0]))
        )
        object.__setattr__(self, "hysteresis", hysteresis)
        object.__setattr__(self, "stiffness", stiffness)
        object.__setattr__(self, "friction", NoFriction() if friction is None else friction)
        mf = NoFriction() if motor_friction is None else motor_friction
        object.__setattr__(self, "motor_friction", mf)
        object.__setattr__(self, "coupling", coupling)
        object.__setattr__(self, "rotor_on_link_inertia", bool(rotor_on_link_inertia))
        object.__setattr__(self, "source", str(source))
        if not isinstance(self.stiffness, StiffnessModel):
            raise ParameterError("stiffness", self.stiffness, "a StiffnessModel")
        if not isinstance(self.friction, FrictionModel):
            raise ParameterError("friction", self.friction, "a FrictionModel")
        if not isinstance(self.motor_friction, FrictionModel):
            raise ParameterError("motor_friction", self.motor_friction, "a FrictionModel")
        if hysteresis is not None:
            if not isinstance(hysteresis, HysteresisModel):
                raise ParameterError("hysteresis", hysteresis, "a HysteresisModel or None")
            hysteresis.check_size(self.n)
        self.motor_friction.check_size(self.n)
        self.stiffness.check_size(self.n)
        self.friction.check_size(self.n)
        if self.coupling not in COUPLING_MODES:
            raise ParameterError("coupling", self.coupling, f"one of {COUPLING_MODES}")
        if self.rotor_on_link_inertia and self.coupling != "constant":
            raise ParameterError(
                "rotor_on_link_inertia",
                True,
                "used with coupling='constant' only ('rotor_bodies' always includes the "
                "rotors in the link inertia; 'none' is the paper's reduced model)",
            )

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.rotor_inertia.shape[0])

    @classmethod
    def from_motor_side(
        cls,
        gear_ratio: ArrayLike,
        rotor_inertia: ArrayLike,
        stiffness: StiffnessModel,
        *,
        damping: ArrayLike | None = None,
        backlash: ArrayLike | None = None,
        backlash_smoothing: ArrayLike | None = None,
        motor_friction: FrictionModel | None = None,
        hysteresis: HysteresisModel | None = None,
        **link_side: Any,
    ) -> MotorLayer:
        """A layer from a datasheet's motor-side values, reflected through the gear.

        J = N² J_rotor, and every element before the gear acts on the link side as N
        times its torque at N times the deflection or rate (:mod:`fjmanip.motor.gearing`);
        ``[motor] side = "motor"`` in a TOML does the same.

        Parameters
        ----------
        gear_ratio : array_like
            N per joint, shape (n,) or scalar, > 0.
        rotor_inertia : array_like
            The rotor's own inertia, shape (n,), kg·m².
        stiffness : StiffnessModel
            The spring, motor-side (deflection in motor radians).
        damping, backlash, backlash_smoothing : array_like, optional
            Motor-side values (N·m·s/rad, rad, rad).
        motor_friction, hysteresis : optional
            Motor-side models.
        **link_side
            The other :class:`MotorLayer` arguments (link-side friction, coupling, ...).
        """
        from .gearing import reflected, reflected_array

        jm = positive_vector("rotor_inertia", rotor_inertia)
        n = jm.shape[0]
        ratio = positive_vector("gear_ratio", np.full(n, gear_ratio) if np.ndim(gear_ratio) == 0
                                else gear_ratio, n)  # fmt: skip

        def scaled(v: ArrayLike | None, e: int) -> Any:
            return None if v is None else reflected_array(np.broadcast_to(v, (n,)), ratio, e)

        return cls(
            reflected_array(jm, ratio, 2),
            reflected(stiffness, ratio),
            damping=scaled(damping, 2),
            backlash=scaled(backlash, -1),
            backlash_smoothing=scaled(backlash_smoothing, -1),
            motor_friction=None if motor_friction is None else reflected(motor_friction, ratio),
            hysteresis=None if hysteresis is None else reflected(hysteresis, ratio),
            gear_ratio=ratio,
            **link_side,
        )

    def stateful_elements(self) -> tuple[tuple[str, StatefulElement], ...]:
        """The drive elements with internal states, by side, in the state's order.

        ``("friction", f)`` (driven by q̇), ``("motor_friction", f_m)`` (by q̇_m) and
        ``("hysteresis", h)`` (by q̇_m − q̇), those present; each adds n states.
        """
        out: list[tuple[str, StatefulElement]] = []
        for side in ("friction", "motor_friction", "hysteresis"):
            element = getattr(self, side)
            if isinstance(element, StatefulElement):
                out.append((side, element))
        return tuple(out)

    def replace(self, **changes: Any) -> MotorLayer:
        """A copy with some fields changed (validated again).

        Parameters
        ----------
        **changes
            Fields to change, by name (``rotor_inertia``, ``stiffness``, ...).
        """
        current = {f.name: getattr(self, f.name) for f in fields(self)}
        return MotorLayer(**{**current, **changes})


def _joint_names(joints: Sequence[str] | None, n: int) -> tuple[str, ...] | None:
    """``joints`` checked: n distinct non-empty names, or None."""
    if joints is None:
        return None
    if not isinstance(joints, list | tuple) or not all(isinstance(j, str) and j for j in joints):
        raise ParameterError("joints", joints, "a list of joint names (strings)")
    names = tuple(joints)
    if len(names) != n or len(set(names)) != n:
        raise ParameterError("joints", list(names), f"{n} distinct names, one per rotor inertia")
    return names
