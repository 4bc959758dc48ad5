"""A flexible spatial arm built in MuJoCo from its Pinocchio model, for an independent check.

Every link becomes a MuJoCo body with the Pinocchio body's mass, centre of mass and
inertia tensor, placed by the joint placement and turning about the same axis; every
joint j gets a rotor: a hinge body on the link that carries joint j, at the joint's
placement and about its axis, with axial inertia J_m,j; every spring is a fixed tendon
q_m − q of stiffness k. Gravity is MuJoCo's own.

MuJoCo needs a physical rotor (inertia diag(J/2, J/2, J) about its axis, and a tiny
mass), whereas fjmanip's rotor bodies carry the axial inertia J a aᵀ alone (the rotor's
mass and transverse inertia belong to the link, :func:`fjmanip.motor.coupling.rotor_body_model`).
The transverse part (J/2)(I − a aᵀ) is symmetric about a, so it moves rigidly with the
carrying link whatever the rotor angle: :func:`with_rotor_shells` adds it (and the tiny
mass) to a copy of the carrying link in the Pinocchio model, and the two models describe
the same mechanism exactly. MuJoCo integrates with its RK4 at the same step.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from fjmanip import FlexibleJointPlant, LinearStiffness, MotorLayer, load_robot
from fjmanip.plant import FreeFloatingPlant, Spacecraft
from fjmanip.robot.link_model import LinkModel
from fjmanip.steppers import make_stepper

#: Mass of each MuJoCo rotor body (MuJoCo refuses a massless moving body), kg.
ROTOR_MASS = 1e-6
_AXES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}


def _axis(joint: Any) -> NDArray[np.float64]:
    name = joint.shortname()
    if name == "JointModelRevoluteUnaligned":
        return np.array(joint.extract().axis, float)
    return np.eye(3)[_AXES[name]]


def with_rotor_shells(
    link: LinkModel, rotor_inertia: NDArray[np.float64], on_root: bool = False
) -> LinkModel:
    """A copy of ``link`` whose links also carry the rotors' transverse inertia and mass.

    ``on_root``: also the rotors on the arm's root link (they move with a free base; the
    free-floating tree takes the root link's inertia into the spacecraft body).
    """
    model = link.model.copy()
    for j in range(1, model.njoints):
        parent = int(model.parents[j])
        if parent == 0 and not on_root:
            continue  # a rotor on the fixed base: its shell does not move
        a = _axis(model.joints[j])
        jm = float(rotor_inertia[j - 1])
        shell = pin.Inertia(ROTOR_MASS, np.zeros(3), 0.5 * jm * (np.eye(3) - np.outer(a, a)))
        model.inertias[parent] = model.inertias[parent] + shell.se3Action(model.jointPlacements[j])
    return load_robot(model, end_effector=link.end_effector, gravity=link.gravity)


def _six(inertia: NDArray[np.float64]) -> list[float]:
    """MuJoCo's fullinertia order: ixx iyy izz ixy ixz iyz."""
    t = inertia
    return [t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2]]


def _wxyz(rotation: NDArray[np.float64]) -> list[float]:
    quat = pin.Quaternion(rotation)
    return [quat.w, quat.x, quat.y, quat.z]


def _fmt(v: Any) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.ravel(v))


def spatial_mjcf(
    link: LinkModel, motor: MotorLayer, h: float, spacecraft: Spacecraft | None = None
) -> str:
    """MJCF of the flexible arm (module docstring), RK4 step ``h``.

    With ``spacecraft``, the arm sits on a body with a free joint (MuJoCo's 6-D joint),
    starting at the inverse of the mounting pose as in
    :class:`~fjmanip.plant.FreeFloatingPlant`.
    """
    model = link.model
    if not isinstance(motor.stiffness, LinearStiffness):
        raise ValueError("linear springs only (MuJoCo tendons)")
    k = motor.stiffness.k
    children: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)

    mount = pin.SE3.Identity() if spacecraft is None else spacecraft.mounting

    def placed(j: int) -> pin.SE3:
        M = model.jointPlacements[j]
        return mount * M if int(model.parents[j]) == 0 else M

    def body(j: int, indent: str) -> str:
        M = placed(j)
        quat = pin.Quaternion(M.rotation)
        Y = model.inertias[j]
        full = _six(Y.inertia)
        a = _axis(model.joints[j])
        inner = "".join(rotor(c, indent + "  ") for c in children.get(j, []))
        inner += "".join(body(c, indent + "  ") for c in children.get(j, []))
        return (
            f'{indent}<body name="link{j}" pos="{_fmt(M.translation)}" '
            f'quat="{_fmt([quat.w, quat.x, quat.y, quat.z])}">\n'
            f'{indent}  <joint name="q{j}" type="hinge" axis="{_fmt(a)}"/>\n'
            f'{indent}  <inertial pos="{_fmt(Y.lever)}" mass="{Y.mass:.17g}" '
            f'fullinertia="{_fmt(full)}"/>\n{inner}{indent}</body>\n'
        )

    def rotor(j: int, indent: str) -> str:
        M = placed(j)
        quat = pin.Quaternion(M.rotation)
        a = _axis(model.joints[j])
        jm = float(motor.rotor_inertia[j - 1])
        full = _six(0.5 * jm * (np.eye(3) - np.outer(a, a)) + jm * np.outer(a, a))
        return (
            f'{indent}<body name="rotor{j}" pos="{_fmt(M.translation)}" '
            f'quat="{_fmt([quat.w, quat.x, quat.y, quat.z])}">\n'
            f'{indent}  <joint name="qm{j}" type="hinge" axis="{_fmt(a)}"/>\n'
            f'{indent}  <inertial pos="0 0 0" mass="{ROTOR_MASS}" fullinertia="{_fmt(full)}"/>\n'
            f"{indent}</body>\n"
        )

    roots = children.get(0, [])
    world = "".join(rotor(j, "    ") for j in roots) + "".join(body(j, "    ") for j in roots)
    if spacecraft is not None:
        start = mount.inverse()
        quat = pin.Quaternion(start.rotation)
        root = model.inertias[0]  # the arm's own root link, fixed to the spacecraft
        extra = ""
        if root.mass > 0:
            Mr = mount
            extra = (
                f'      <body name="arm_root" pos="{_fmt(Mr.translation)}" '
                f'quat="{_fmt(_wxyz(Mr.rotation))}">\n'
                f'        <inertial pos="{_fmt(root.lever)}" mass="{root.mass:.17g}" '
                f'fullinertia="{_fmt(_six(root.inertia))}"/>\n      </body>\n'
            )
        world = (
            f'    <body name="spacecraft" pos="{_fmt(start.translation)}" '
            f'quat="{_fmt([quat.w, quat.x, quat.y, quat.z])}">\n'
            f'      <freejoint name="base"/>\n'
            f'      <inertial pos="0 0 0" mass="{spacecraft.mass:.17g}" '
            f'fullinertia="{_fmt(_six(spacecraft.inertia))}"/>\n{extra}'
            + "".join("  " + line + "\n" for line in world.splitlines())
            + "    </body>\n"
        )
    n = link.n
    tendons = "\n".join(
        f'    <fixed name="spring{j}" stiffness="{k[j - 1]:.17g}" springlength="0">'
        f'<joint joint="qm{j}" coef="1"/><joint joint="q{j}" coef="-1"/></fixed>'
        for j in range(1, n + 1)
    )
    motors = "\n".join(f'    <motor joint="qm{j}" gear="1"/>' for j in range(1, n + 1))
    return f"""<mujoco model="{model.name}_flexible">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{h:.17g}" integrator="RK4" gravity="{_fmt(link.gravity)}">
    <flag contact="disable"/>
  </option>
  <worldbody>
{world}  </worldbody>
  <tendon>
{tendons}
  </tendon>
  <actuator>
{motors}
  </actuator>
</mujoco>"""


def _addresses(mj: Any, n: int) -> tuple[list[int], list[int], list[int], list[int]]:
    """The link and rotor hinges' qpos addresses, then their dof addresses."""

    def adr(kind: str, field: str) -> list[int]:
        return [getattr(mj.joint(f"{kind}{j}"), field)[0] for j in range(1, n + 1)]

    return adr("q", "qposadr"), adr("qm", "qposadr"), adr("q", "dofadr"), adr("qm", "dofadr")


def _mj_state(data: Any, jq: list[int], jm: list[int], vq: list[int], vm: list[int]) -> Any:
    """MuJoCo's state in fjmanip's layout [q, q_m, q̇, q̇_m]."""
    return np.concatenate([data.qpos[jq], data.qpos[jm], data.qvel[vq], data.qvel[vm]])


def run_both(
    link: LinkModel,
    motor: MotorLayer,
    torque: Callable[[float, NDArray[np.float64]], NDArray[np.float64]],
    q0: NDArray[np.float64],
    qm0: NDArray[np.float64],
    duration: float,
    dt: float = 1e-3,
    substeps: int = 4,
) -> dict[str, NDArray[np.float64]]:
    """The same torque law τ(t, z) (held over each dt) on fjmanip and on MuJoCo.

    Each side feeds the law its own state z = [q, q_m, q̇, q̇_m] at the sample times.
    Returns the link angles of both, shape (N + 1, n) each (``q_fjmanip``, ``q_mujoco``).
    """
    n = link.n
    plant = FlexibleJointPlant(with_rotor_shells(link, motor.rotor_inertia), motor)
    stepper = make_stepper(plant, dt, substeps, "numpy")
    mj = mujoco.MjModel.from_xml_string(spatial_mjcf(link, motor, dt / substeps))
    data = mujoco.MjData(mj)
    jq, jm, vq, vm = _addresses(mj, n)
    data.qpos[jq], data.qpos[jm] = q0, qm0
    z = np.concatenate([q0, qm0, np.zeros(2 * n)])
    N = round(duration / dt)
    out_f, out_m = np.zeros((N + 1, n)), np.zeros((N + 1, n))
    out_f[0], out_m[0] = q0, q0
    for kk in range(N):
        t = kk * dt
        z = stepper.step(z, torque(t, z))
        data.ctrl[:] = torque(t, _mj_state(data, jq, jm, vq, vm))
        for _ in range(substeps):
            mujoco.mj_step(mj, data)
        out_f[kk + 1], out_m[kk + 1] = z[:n], data.qpos[jq]
    return {"q_fjmanip": out_f, "q_mujoco": out_m}


def run_both_floating(
    link: LinkModel,
    motor: MotorLayer,
    spacecraft: Spacecraft,
    torque: Callable[[float, NDArray[np.float64]], NDArray[np.float64]],
    q0: NDArray[np.float64],
    duration: float,
    dt: float = 1e-3,
    substeps: int = 4,
) -> dict[str, NDArray[np.float64]]:
    """The same torque law on fjmanip's free-floating plant and on MuJoCo's free joint.

    Both start at rest (zero momentum) with q_m = q0. Returns the link angles (N + 1, n)
    and the base positions (N + 1, 3) and rotation matrices (N + 1, 3, 3) of both.
    """
    n = link.n
    shelled = with_rotor_shells(link, motor.rotor_inertia, on_root=True)
    plant = FreeFloatingPlant(shelled, motor, spacecraft)
    stepper = make_stepper(plant, dt, substeps)
    mj = mujoco.MjModel.from_xml_string(spatial_mjcf(link, motor, dt / substeps, spacecraft))
    data = mujoco.MjData(mj)
    jq, jm, vq, vm = _addresses(mj, n)
    b = mj.joint("base").qposadr[0]
    data.qpos[jq], data.qpos[jm] = q0, q0
    z = plant.initial_state(q0)
    N = round(duration / dt)
    out = {k: np.zeros((N + 1, n)) for k in ("q_fjmanip", "q_mujoco")}
    out |= {k: np.zeros((N + 1, 3)) for k in ("base_fjmanip", "base_mujoco")}
    out |= {k: np.zeros((N + 1, 3, 3)) for k in ("R_fjmanip", "R_mujoco")}

    def record(i: int) -> None:
        pose = pin.XYZQUATToSE3(plant.base_pose(z))
        out["q_fjmanip"][i], out["q_mujoco"][i] = z[:n], data.qpos[jq]
        out["base_fjmanip"][i], out["base_mujoco"][i] = pose.translation, data.qpos[b : b + 3]
        w, x, y, zq = data.qpos[b + 3 : b + 7]
        out["R_fjmanip"][i] = pose.rotation
        out["R_mujoco"][i] = pin.Quaternion(w, x, y, zq).matrix()

    record(0)
    for kk in range(N):
        t = kk * dt
        z = stepper.step(z, torque(t, z))
        data.ctrl[:] = torque(t, _mj_state(data, jq, jm, vq, vm))
        for _ in range(substeps):
            mujoco.mj_step(mj, data)
        record(kk + 1)
    return out
