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


def with_rotor_shells(link: LinkModel, rotor_inertia: NDArray[np.float64]) -> LinkModel:
    """A copy of ``link`` whose links also carry the rotors' transverse inertia and mass."""
    model = link.model.copy()
    for j in range(1, model.njoints):
        parent = int(model.parents[j])
        if parent == 0:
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


def _fmt(v: Any) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.ravel(v))


def spatial_mjcf(link: LinkModel, motor: MotorLayer, h: float) -> str:
    """MJCF of the flexible arm (module docstring), RK4 step ``h``."""
    model = link.model
    if not isinstance(motor.stiffness, LinearStiffness):
        raise ValueError("linear springs only (MuJoCo tendons)")
    k = motor.stiffness.k
    children: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)

    def body(j: int, indent: str) -> str:
        M = model.jointPlacements[j]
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
        M = model.jointPlacements[j]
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
    jq = [mj.joint(f"q{j}").qposadr[0] for j in range(1, n + 1)]
    jm = [mj.joint(f"qm{j}").qposadr[0] for j in range(1, n + 1)]
    vq = [mj.joint(f"q{j}").dofadr[0] for j in range(1, n + 1)]
    vm = [mj.joint(f"qm{j}").dofadr[0] for j in range(1, n + 1)]
    data.qpos[jq], data.qpos[jm] = q0, qm0
    z = np.concatenate([q0, qm0, np.zeros(2 * n)])
    N = round(duration / dt)
    out_f, out_m = np.zeros((N + 1, n)), np.zeros((N + 1, n))
    out_f[0], out_m[0] = q0, q0
    for kk in range(N):
        t = kk * dt
        z = stepper.step(z, torque(t, z))
        zm = np.concatenate([data.qpos[jq], data.qpos[jm], data.qvel[vq], data.qvel[vm]])
        data.ctrl[:] = torque(t, zm)
        for _ in range(substeps):
            mujoco.mj_step(mj, data)
        out_f[kk + 1], out_m[kk + 1] = z[:n], data.qpos[jq]
    return {"q_fjmanip": out_f, "q_mujoco": out_m}
