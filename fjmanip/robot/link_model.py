"""Rigid link dynamics and kinematics of a serial arm, computed by Pinocchio.

:class:`LinkModel` wraps a *copy* of a ``pinocchio.Model`` (the user's model is never
mutated) and exposes the link-side quantities of eq. (1): the link inertia matrix
M(q) (CRBA), the Coriolis matrix C(q, q̇) (Christoffel form, so Ṁ − 2C is
skew-symmetric), the nonlinear effects C(q, q̇)q̇ + g(q) (RNEA), forward dynamics
(ABA), and the kinematics of a frame: position x_r = Ω(q) (4), Jacobian J(q) (3) and
the bias acceleration J̇(q, q̇)q̇.

The rotor inertia of a flexible joint lives on the motor side of the spring
(:mod:`fjmanip.motor`), so ``model.armature`` must stay zero here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import ParameterError, UnsupportedJointError
from .tree import chain_tip, find_frame

__all__ = [
    "CONTINUOUS_JOINTS",
    "PRISMATIC_JOINTS",
    "REVOLUTE_JOINTS",
    "SUPPORTED_JOINTS",
    "FrameKinematics",
    "Kinematics",
    "LinkModel",
    "reach",
]

#: Pinocchio joint types with one rotational coordinate (nq = nv = 1).
REVOLUTE_JOINTS: tuple[str, ...] = (
    "JointModelRX",
    "JointModelRY",
    "JointModelRZ",
    "JointModelRevoluteUnaligned",
)
#: Pinocchio joint types with one translational coordinate (nq = nv = 1).
PRISMATIC_JOINTS: tuple[str, ...] = (
    "JointModelPX",
    "JointModelPY",
    "JointModelPZ",
    "JointModelPrismaticUnaligned",
)
#: Every joint type fjmanip can actuate through a flexible joint.
SUPPORTED_JOINTS: tuple[str, ...] = REVOLUTE_JOINTS + PRISMATIC_JOINTS
#: Continuous (unbounded revolute, nq = 2) joints, turned into revolute joints with
#: unbounded limits: the same axis, placement and motion, one angle coordinate.
CONTINUOUS_JOINTS: dict[str, str] = {
    "JointModelRUBX": "JointModelRX",
    "JointModelRUBY": "JointModelRY",
    "JointModelRUBZ": "JointModelRZ",
    "JointModelRevoluteUnboundedUnaligned": "JointModelRevoluteUnaligned",
}


def _angle_coordinates(model: pin.Model) -> tuple[pin.Model, list[str]]:
    """``model`` with every continuous joint made a revolute one (angle coordinate).

    A continuous joint's configuration is (cos θ, sin θ); a flexible joint's motor and
    link angles are plain angles, so the joint is rebuilt as the revolute joint of the
    same axis and placement, with limits ±∞. Returns the model and the joints changed.
    """
    kinds = [model.joints[j].shortname() for j in range(1, model.njoints)]
    if not any(k in CONTINUOUS_JOINTS for k in kinds):
        return model, []
    out = pin.Model()
    out.name = model.name
    changed = []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        kind = jm.shortname()
        if kind in CONTINUOUS_JOINTS:
            changed.append(str(model.names[j]))
            if kind == "JointModelRevoluteUnboundedUnaligned":
                new = pin.JointModelRevoluteUnaligned(np.asarray(jm.extract().axis))
            else:
                new = getattr(pin, CONTINUOUS_JOINTS[kind])()
            lo, hi = np.array([-np.inf]), np.array([np.inf])
        else:
            new = jm
            lo = np.asarray(model.lowerPositionLimit[jm.idx_q : jm.idx_q + jm.nq])
            hi = np.asarray(model.upperPositionLimit[jm.idx_q : jm.idx_q + jm.nq])
        effort = np.asarray(model.effortLimit[jm.idx_v : jm.idx_v + jm.nv])
        velocity = np.asarray(model.velocityLimit[jm.idx_v : jm.idx_v + jm.nv])
        name, place = str(model.names[j]), model.jointPlacements[j]
        jid = out.addJoint(int(model.parents[j]), new, place, name, effort, velocity, lo, hi)
        out.appendBodyToJoint(jid, model.inertias[j], pin.SE3.Identity())
    for f in list(model.frames)[1:]:
        frame = pin.Frame(f.name, f.parentJoint, f.parentFrame, f.placement, f.type, f.inertia)
        out.addFrame(frame, False)  # its inertia is in the joint's body already
    out.gravity = model.gravity
    return out, changed


_GRAVITY = np.array([0.0, 0.0, -9.81])


class Kinematics(Protocol):
    """What an output evaluates: a link model or a free-floating arm's kinematics.

    A :class:`LinkModel`, or :class:`fjmanip.plant.FloatingKinematics` at one base pose.
    """

    @property
    def n(self) -> int:
        """Number of joints."""
        ...

    def frame_jacobian(
        self, q: NDArray[np.float64], frame: str | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(position (3,), rotation (3, 3), Jacobian (6, n)) of a frame, world-aligned."""
        ...

    def frame_position(
        self, q: NDArray[np.float64], frame: str | None = None
    ) -> NDArray[np.float64]:
        """A frame's origin, shape (3,), m."""
        ...


@dataclass(frozen=True)
class FrameKinematics:
    """Kinematics of one frame at one state, all in the world-aligned frame.

    Attributes
    ----------
    position : numpy.ndarray
        Frame origin in the world, shape (3,), m.
    rotation : numpy.ndarray
        Frame orientation in the world, shape (3, 3).
    jacobian : numpy.ndarray
        Frame Jacobian [linear; angular], shape (6, n), in the LOCAL_WORLD_ALIGNED
        convention (origin velocity in m/s, angular velocity in rad/s, world axes).
    velocity : numpy.ndarray
        J(q) q̇, shape (6,).
    bias_acceleration : numpy.ndarray
        Classical acceleration at zero joint acceleration, J̇(q, q̇) q̇, shape (6,).
    """

    position: NDArray[np.float64]
    rotation: NDArray[np.float64]
    jacobian: NDArray[np.float64]
    velocity: NDArray[np.float64]
    bias_acceleration: NDArray[np.float64]


class LinkModel:
    """Rigid link dynamics of a serial arm (eq. (1) without the spring), on Pinocchio.

    Parameters
    ----------
    model : pinocchio.Model
        The arm; it is copied, never modified.
    end_effector : str, optional
        Name of the end-effector frame (a name several frames share means the link,
        :func:`~fjmanip.robot.tree.find_frame`). Defaults to the tip of the model's
        chain (:func:`~fjmanip.robot.tree.chain_tip`), or its last frame for a tree.
    gravity : bool or array_like, optional
        ``False`` (default, space robot), ``True`` for (0, 0, −9.81) m/s², or a
        gravity vector of shape (3,) in m/s².
    name : str, optional
        A label for results and figures.

    Raises
    ------
    UnsupportedJointError
        If a joint is not one of :data:`SUPPORTED_JOINTS`.
    ParameterError
        If the model carries a non-zero ``armature`` (rotor inertia belongs to the motor
        layer of a flexible-joint model).
    FrameNotFoundError
        If ``end_effector`` is not a frame of the model.
    """

    def __init__(
        self,
        model: pin.Model,
        end_effector: str | None = None,
        gravity: bool | ArrayLike = False,
        name: str = "",
    ) -> None:
        model, self.continuous_joints = _angle_coordinates(pin.Model(model))
        for jid in range(1, model.njoints):
            jtype = model.joints[jid].shortname()
            if jtype not in SUPPORTED_JOINTS:
                raise UnsupportedJointError(model.names[jid], jtype, SUPPORTED_JOINTS)
        if model.nv == 0:
            raise ParameterError("model", model.name, "an arm with at least one actuated joint")
        if np.any(np.asarray(model.armature) != 0.0):
            raise ParameterError(
                "model.armature",
                np.asarray(model.armature).tolist(),
                "zero: in a flexible-joint model the rotor inertia lives on the motor side; "
                "give it as MotorLayer(rotor_inertia=...) instead",
            )
        if gravity is False:
            g = np.zeros(3)
        elif gravity is True:
            g = _GRAVITY.copy()
        else:
            g = as_vector("gravity", gravity, 3)
        model.gravity = pin.Motion(g, np.zeros(3))
        self._model = model
        self._data = model.createData()
        self.name = name or model.name
        self.gravity: NDArray[np.float64] = g
        if end_effector is None:
            end_effector = chain_tip(model) or str(model.frames[len(model.frames) - 1].name)
        self._fid = find_frame(model, end_effector)
        self.end_effector = end_effector
        self._zero = np.zeros(model.nv)
        #: Where the model came from, for visual models: ``{"urdf", "package_dirs",
        #: "locked", "reference"}`` (set by :func:`~fjmanip.robot.load_robot`), or empty.
        self.source: dict[str, Any] = {}
        _check_inertia(model, self._data)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the constructor's arguments (the Pinocchio model pickles itself)."""
        args = (self._model, self.end_effector, self.gravity.copy(), self.name)
        return (LinkModel, args, {"source": dict(self.source)})

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.source = dict(state.get("source", {}))

    # ------------------------------------------------------------------ structure
    @property
    def model(self) -> pin.Model:
        """A copy-safe handle of the wrapped Pinocchio model (do not mutate it)."""
        return self._model

    @property
    def n(self) -> int:
        """Number of actuated joints."""
        return int(self._model.nv)

    @property
    def joint_names(self) -> list[str]:
        """Names of the actuated joints, in coordinate order."""
        return [str(nm) for nm in self._model.names[1:]]

    @property
    def joint_types(self) -> list[str]:
        """Pinocchio short names of the joint types, in coordinate order."""
        return [self._model.joints[j].shortname() for j in range(1, self._model.njoints)]

    def position_limits(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Lower and upper position limits, shape (n,) each, rad or m.

        ±inf where the URDF gives none: an infinite or huge bound (beyond ±1e10), or a
        pair with lower ≥ upper (a URDF's ``0, 0`` means "none given").
        """
        lo = np.asarray(self._model.lowerPositionLimit, float).copy()
        hi = np.asarray(self._model.upperPositionLimit, float).copy()
        lo[~np.isfinite(lo) | (lo < -1e10)] = -np.inf
        hi[~np.isfinite(hi) | (hi > 1e10)] = np.inf
        bad = lo >= hi
        lo[bad], hi[bad] = -np.inf, np.inf
        return lo, hi

    @property
    def frame_names(self) -> list[str]:
        """Names of all frames of the model."""
        return [f.name for f in self._model.frames]

    @property
    def parents(self) -> list[int]:
        """For each joint (0-based), the index of its parent joint, or −1 for the base."""
        return [int(self._model.parents[j]) - 1 for j in range(1, self._model.njoints)]

    @property
    def all_revolute(self) -> bool:
        """Whether every joint is revolute."""
        return all(t in REVOLUTE_JOINTS for t in self.joint_types)

    def neutral(self) -> NDArray[np.float64]:
        """The neutral configuration, shape (n,)."""
        return np.array(pin.neutral(self._model))

    # ------------------------------------------------------------------ dynamics
    def mass_matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Link inertia matrix M(q) of eq. (1) by CRBA, shape (n, n), SI units.

        Parameters
        ----------
        q : numpy.ndarray
            Link configuration, shape (n,), rad or m.
        """
        M = pin.crba(self._model, self._data, q)
        M = np.triu(M) + np.triu(M, 1).T
        return M

    def coriolis_matrix(
        self, q: NDArray[np.float64], dq: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Coriolis matrix C(q, q̇) of eq. (1), shape (n, n) (Christoffel form).

        Parameters
        ----------
        q, dq : numpy.ndarray
            Link angles (rad) and rates (rad/s), shape (n,).
        """
        return np.array(pin.computeCoriolisMatrix(self._model, self._data, q, dq))

    def nonlinear_effects(
        self, q: NDArray[np.float64], dq: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """C(q, q̇)q̇ + g(q) by RNEA, shape (n,), N·m (or N for prismatic joints).

        Parameters
        ----------
        q, dq : numpy.ndarray
            Link angles (rad) and rates (rad/s), shape (n,).
        """
        return np.array(pin.rnea(self._model, self._data, q, dq, self._zero))

    def gravity_torque(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Generalised gravity g(q), shape (n,); zero unless gravity is on.

        Parameters
        ----------
        q : numpy.ndarray
            Link configuration, shape (n,).
        """
        return np.array(pin.computeGeneralizedGravity(self._model, self._data, q))

    def gravity_torque_derivative(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """∂g/∂q, shape (n, n), N·m/rad (symmetric: the Hessian of the links' potential).

        Parameters
        ----------
        q : numpy.ndarray
            Link configuration, shape (n,).
        """
        return np.array(pin.computeGeneralizedGravityDerivatives(self._model, self._data, q))

    def forward_dynamics(
        self, q: NDArray[np.float64], dq: NDArray[np.float64], tau: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Link acceleration q̈ = M⁻¹(τ − Cq̇ − g) by ABA, shape (n,), rad/s².

        Parameters
        ----------
        q, dq : numpy.ndarray
            Link angles (rad) and rates (rad/s), shape (n,).
        tau : numpy.ndarray
            Joint torque, shape (n,), N·m.
        """
        return np.array(pin.aba(self._model, self._data, q, dq, tau))

    def inverse_dynamics(
        self, q: NDArray[np.float64], dq: NDArray[np.float64], ddq: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """The joint torque M(q)q̈ + C(q, q̇)q̇ + g(q) by RNEA, shape (n,), N·m.

        Parameters
        ----------
        q, dq, ddq : numpy.ndarray
            Link angles (rad), rates (rad/s) and accelerations (rad/s²), shape (n,).
        """
        return np.array(pin.rnea(self._model, self._data, q, dq, ddq))

    def inverse_dynamics_derivatives(
        self, q: NDArray[np.float64], dq: NDArray[np.float64], ddq: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """∂τ/∂q, ∂τ/∂q̇ and ∂τ/∂q̈ = M(q) of the inverse dynamics, each shape (n, n).

        Pinocchio's analytical RNEA derivatives (Carpentier and Mansard, RSS 2018).

        Parameters
        ----------
        q, dq, ddq : numpy.ndarray
            Link angles (rad), rates (rad/s) and accelerations (rad/s²), shape (n,).
        """
        d_q, d_v, d_a = pin.computeRNEADerivatives(self._model, self._data, q, dq, ddq)
        M = np.array(d_a)
        return np.array(d_q), np.array(d_v), np.triu(M) + np.triu(M, 1).T

    def integrate(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        """The configuration reached from q along the tangent v in unit time, shape (n,).

        Parameters
        ----------
        q : numpy.ndarray
            Link configuration, shape (n,).
        v : numpy.ndarray
            Tangent displacement, shape (n,), rad or m.
        """
        return np.array(pin.integrate(self._model, q, v))

    def kinetic_energy(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> float:
        """Link kinetic energy ½ q̇ᵀM(q)q̇ (J).

        Parameters
        ----------
        q, dq : numpy.ndarray
            Link angles (rad) and rates (rad/s), shape (n,).
        """
        return float(pin.computeKineticEnergy(self._model, self._data, q, dq))

    # ------------------------------------------------------------------ kinematics
    def frame_kinematics(
        self, q: NDArray[np.float64], dq: NDArray[np.float64], frame: str | None = None
    ) -> FrameKinematics:
        """Position, orientation, Jacobian, velocity and bias acceleration of a frame.

        Parameters
        ----------
        q, dq : numpy.ndarray
            Link configuration (rad) and velocity (rad/s), shape (n,).
        frame : str, optional
            Frame name; the end effector by default.
        """
        fid = self._fid if frame is None else self.frame_id(frame)
        m, d = self._model, self._data
        pin.forwardKinematics(m, d, q, dq, self._zero)
        pin.computeJointJacobians(m, d, q)
        oMf = pin.updateFramePlacement(m, d, fid)
        J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
        a = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
        return FrameKinematics(
            position=np.array(oMf.translation),
            rotation=np.array(oMf.rotation),
            jacobian=np.array(J),
            velocity=J @ dq,
            bias_acceleration=np.array(a.vector),
        )

    def frame_jacobian(
        self, q: NDArray[np.float64], frame: str | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(position (3,), rotation (3, 3), Jacobian (6, n)) of a frame, world-aligned.

        Parameters
        ----------
        q : numpy.ndarray
            Link configuration, shape (n,).
        frame : str, optional
            Frame name; the end effector by default.


        The cheap subset of :meth:`frame_kinematics` a controller needs each sample.
        """
        fid = self._fid if frame is None else self.frame_id(frame)
        m, d = self._model, self._data
        pin.computeJointJacobians(m, d, q)
        oMf = pin.updateFramePlacement(m, d, fid)
        J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
        return oMf.translation, oMf.rotation, J  # copies made by the bindings

    def frame_position(
        self, q: NDArray[np.float64], frame: str | None = None
    ) -> NDArray[np.float64]:
        """Frame origin x_r = Ω(q) of eq. (4), shape (3,), m.

        Parameters
        ----------
        q : numpy.ndarray
            Link configuration, shape (n,).
        frame : str, optional
            Frame name; the end effector by default.
        """
        fid = self._fid if frame is None else self.frame_id(frame)
        pin.forwardKinematics(self._model, self._data, q)
        return np.array(pin.updateFramePlacement(self._model, self._data, fid).translation)

    def frame_id(self, frame: str) -> int:
        """Pinocchio index of a frame, with a clear error if it is missing.

        Parameters
        ----------
        frame : str
            Frame name.
        """
        return find_frame(self._model, frame)

    def joint_axes_world(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Unit axis of each joint in world coordinates, shape (n, 3).

        Parameters
        ----------
        q : numpy.ndarray
            Link configuration, shape (n,).
        """
        m, d = self._model, self._data
        pin.computeJointJacobians(m, d, q)
        J = d.J  # WORLD convention: column j is the joint's motion subspace
        axes = np.empty((self.n, 3))
        for j, t in enumerate(self.joint_types):
            col = J[:, m.idx_vs[j + 1]]
            axes[j] = col[3:] if t in REVOLUTE_JOINTS else col[:3]
        return axes

    def angular_jacobian(self, q: NDArray[np.float64], joint: int) -> NDArray[np.float64]:
        """Angular-velocity Jacobian of the body moved by joint ``joint`` (0-based).

        Parameters
        ----------
        q : numpy.ndarray
            Link configuration, shape (n,).
        joint : int
            The joint (0-based) whose body's angular Jacobian is wanted; −1 for the base.


        ``joint = -1`` is the fixed base (zero Jacobian). Shape (3, n).
        """
        if joint < 0:
            return np.zeros((3, self.n))
        pin.computeJointJacobians(self._model, self._data, q)
        J = pin.getJointJacobian(self._model, self._data, joint + 1, pin.WORLD)
        return np.array(J[3:, :])


def _check_inertia(model: pin.Model, data: pin.Data) -> None:
    """Refuse an arm whose M(q) is singular: a joint that moves no mass or inertia.

    M is checked at the neutral configuration and at two seeded configurations within
    the joint limits (or ±π where the URDF gives none). A link without ``<inertial>``
    whose subtree carries nothing else makes its joint's row of M zero, so ABA returns
    NaN at the first step.
    """
    lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    rng = np.random.default_rng(0)
    for q in (np.array(pin.neutral(model)), *(rng.uniform(lo, hi) for _ in range(2))):
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        lam = np.linalg.eigvalsh(M)
        if lam[0] > 1e-10 * max(1.0, abs(lam[-1])):
            continue
        diag = np.diag(M)
        weak = [
            str(model.names[int(j) + 1])
            for j in np.flatnonzero(diag <= 1e-10 * max(1.0, diag.max()))
        ]
        raise ParameterError(
            "model",
            model.name,
            "an arm whose every actuated joint moves some mass or inertia: the link inertia "
            f"matrix M(q) is singular at q = {np.round(q, 4).tolist()} (smallest eigenvalue "
            f"{lam[0]:.3g})"
            + (f"; joints {weak} move nothing" if weak else "")
            + ". Give the links they carry an <inertial> (mass and inertia) in the URDF, or "
            "lock those joints",
        )


def reach(link: LinkModel) -> float:
    """An upper bound of the end-effector's distance from the first joint, m.

    The sum of the distances between successive joint origins and from the last joint
    to the end-effector frame, taken along the kinematic chain.

    Parameters
    ----------
    link : LinkModel
        The arm.
    """
    model = link.model
    total = 0.0
    for j in range(2, model.njoints):
        total += float(np.linalg.norm(model.jointPlacements[j].translation))
    fr = model.frames[link.frame_id(link.end_effector)]
    total += float(np.linalg.norm(fr.placement.translation))
    return total
