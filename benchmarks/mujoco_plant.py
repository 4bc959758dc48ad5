"""The paper's flexible-joint arm built in MuJoCo, driven by fjmanip's controllers.

Each rotor is its own hinge body; each joint spring is a fixed tendon q_m − q with
stiffness k. For the reduced model (1)–(2) the rotors hang on the world (no inertial
coupling with the links); with ``rotors_on_links=True`` rotor j rides on the body that
carries joint j, which is the coupled model with the rotors' inertia on the links
(fjmanip's ``nonlinear:consistent`` / ``rotor_bodies``). The nonlinear plant's
non-native terms (cubic spring, soft windup, tanh friction) go through MuJoCo's
passive-force callback, so they act at every RK4 stage. MuJoCo integrates with its
own RK4 at the same step h = dt / substeps.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from fjmanip import FlexibleJointPlant, LinearStiffness, Measurement, NoFriction
from fjmanip.paper import PAPER, paper_ideal_model, paper_trajectory


def paper_mjcf(h: float, stiffness: float | None, rotors_on_links: bool) -> str:
    """MJCF of the paper's arm; ``stiffness=None`` leaves the springs to a callback."""
    p = PAPER
    lc, m = p.link_length / 2, p.link_mass
    izz = m * p.link_length**2 / 12
    k = 0.0 if stiffness is None else stiffness
    # transverse rotor inertia J_m/2 keeps MuJoCo's triangle inequality; planar motion
    # (all axes along z) never excites it
    jm = p.rotor_inertia
    rotor = f'<inertial pos="0 0 0" mass="1e-9" diaginertia="{jm / 2} {jm / 2} {jm}"/>'
    hinge2 = '<joint name="qm2" type="hinge" axis="0 0 1"/>'
    rotor2 = f'<body name="rotor2" pos="{p.link_length} 0 0">{hinge2}{rotor}</body>'
    springs = "\n".join(
        f'    <fixed name="spring{i}" stiffness="{k}" springlength="0">'
        f'<joint joint="qm{i}" coef="1"/><joint joint="q{i}" coef="-1"/></fixed>'
        for i in (1, 2)
    )
    return f"""<mujoco model="paper_two_link_flexible">
  <option timestep="{h}" integrator="RK4" gravity="0 0 0"/>
  <worldbody>
    <body name="link1">
      <joint name="q1" type="hinge" axis="0 0 1"/>
      <inertial pos="{lc} 0 0" mass="{m}" diaginertia="1e-12 {izz} {izz}"/>
      <body name="link2" pos="{p.link_length} 0 0">
        <joint name="q2" type="hinge" axis="0 0 1"/>
        <inertial pos="{lc} 0 0" mass="{m}" diaginertia="1e-12 {izz} {izz}"/>
        <site name="ee" pos="{p.link_length} 0 0"/>
      </body>
      {rotor2 if rotors_on_links else ""}
    </body>
    <body name="rotor1"><joint name="qm1" type="hinge" axis="0 0 1"/>{rotor}</body>
    {"" if rotors_on_links else rotor2.replace(f'pos="{p.link_length} 0 0"', 'pos="0 0 0"')}
  </worldbody>
  <tendon>
{springs}
  </tendon>
  <actuator>
    <motor joint="qm1" gear="1"/>
    <motor joint="qm2" gear="1"/>
  </actuator>
</mujoco>"""


@dataclass(frozen=True)
class MujocoPlant:
    """A compiled MuJoCo model of the arm, with the qpos/qvel indices of each joint."""

    model: Any
    data: Any
    jq: list[int]
    jm: list[int]
    dq: list[int]
    dm: list[int]
    passive: Callable[[Any, Any], None] | None  # set with mujoco.set_mjcb_passive

    @contextmanager
    def callbacks(self) -> Iterator[None]:
        """Install the passive-force callback (if any) for the duration of a run."""
        if self.passive is not None:
            mujoco.set_mjcb_passive(self.passive)
        try:
            yield
        finally:
            if self.passive is not None:
                mujoco.set_mjcb_passive(None)


def build(plant: FlexibleJointPlant, h: float, rotors_on_links: bool) -> MujocoPlant:
    """The paper's arm in MuJoCo with ``plant``'s springs and friction, RK4 step ``h``.

    A linear spring without friction becomes the tendon stiffness; anything else goes
    through the passive-force callback, which acts at every RK4 stage.
    """
    motor = plant.motor
    stiffness = motor.stiffness
    native = isinstance(stiffness, LinearStiffness) and isinstance(motor.friction, NoFriction)
    k = float(stiffness.k[0]) if native else None  # type: ignore[attr-defined]
    model = mujoco.MjModel.from_xml_string(paper_mjcf(h, k, rotors_on_links))
    data = mujoco.MjData(model)
    jq = [model.joint(nm).qposadr[0] for nm in ("q1", "q2")]
    jm = [model.joint(nm).qposadr[0] for nm in ("qm1", "qm2")]
    dq_i = [model.joint(nm).dofadr[0] for nm in ("q1", "q2")]
    dm_i = [model.joint(nm).dofadr[0] for nm in ("qm1", "qm2")]
    passive = None
    if not native:
        stiff, fric = motor.stiffness, motor.friction

        def passive(m: Any, d: Any) -> None:
            L = stiff.torque(d.qpos[jm] - d.qpos[jq])
            d.qfrc_passive[dq_i] += L - fric.torque(d.qvel[dq_i])
            d.qfrc_passive[dm_i] -= L

    return MujocoPlant(model, data, jq, jm, dq_i, dm_i, passive)


def run_mujoco(
    plant: FlexibleJointPlant,
    controller: Any,
    q0: np.ndarray,
    duration: float,
    dt: float = 1e-3,
    substeps: int = 1,
    rotors_on_links: bool = False,
) -> dict[str, Any]:
    """Closed loop in MuJoCo with fjmanip's controller, ideal model and trajectory."""
    mp = build(plant, dt / substeps, rotors_on_links)
    model, data, jq, jm, dq_i, dm_i = mp.model, mp.data, mp.jq, mp.jm, mp.dq, mp.dm
    site = model.site("ee").id
    with mp.callbacks():
        data.qpos[jq] = q0
        data.qpos[jm] = q0
        ideal = paper_ideal_model()
        disc = ideal.discretize(dt)
        traj = paper_trajectory()
        xd0, vd0 = traj(0.0)
        xm = np.concatenate([xd0, vd0])
        N = round(duration / dt)
        from fjmanip.controllers import LoopDimensions

        controller.reset(LoopDimensions(2, 2, 4, 4, dt, N))
        # log what fjmanip's result holds: state, torque, end-effector path and rate
        qs, taus = np.zeros((N, 2)), np.zeros((N, 2))
        states, xs, xdots, ees = (
            np.zeros((N, 8)),
            np.zeros((N, 2)),
            np.zeros((N, 2)),
            np.zeros((N, 3)),
        )
        jacp = np.zeros((3, model.nv))
        alpha = PAPER.alpha
        t0 = time.perf_counter()
        for kk in range(N):
            t = kk * dt
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            mujoco.mj_jacSite(model, data, jacp, None, site)
            q, dq = data.qpos[jq].copy(), data.qvel[dq_i].copy()
            qm, dqm = data.qpos[jm].copy(), data.qvel[dm_i].copy()
            J = jacp[:2][:, dq_i]
            x = data.site_xpos[site][:2].copy()
            xdot = J @ dq
            y = alpha * x + xdot
            xrd, vrd = traj(t)
            um = np.concatenate([xrd, vrd])
            ym = ideal.C @ xm
            meas = Measurement(t, q, dq, qm, dqm, x, xdot, J, y, xm, um, ym, ym - y)
            tau = controller(t, meas)
            qs[kk], taus[kk] = q, tau
            states[kk, :2], states[kk, 2:4], states[kk, 4:6], states[kk, 6:] = q, dq, qm, dqm
            xs[kk], xdots[kk], ees[kk] = x, xdot, data.site_xpos[site]
            data.ctrl[:] = tau
            for _ in range(substeps):
                mujoco.mj_step(model, data)
            xm = disc.step(xm, um)
        wall = time.perf_counter() - t0
    return {"q": qs, "tau": taus, "wall_time_s": wall}
