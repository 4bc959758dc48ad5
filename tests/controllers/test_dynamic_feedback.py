"""Dynamic feedback linearisation of the coupled model: its flat map, its solve, its decay."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.linalg import expm

import fjmanip
from fjmanip.controllers.base import LoopDimensions, Measurement
from fjmanip.controllers.dynamic_feedback import DynamicFeedbackLinearization, shifted_jet
from fjmanip.controllers.feedback_linearization import (
    FeedbackLinearization,
    chain_gains,
    coupling_depth,
)
from fjmanip.errors import DimensionError, ModelCouplingWarning, ParameterError
from fjmanip.loop import build_loop, run_loop
from fjmanip.loop.trajectories import CallableTrajectory
from fjmanip.motor.layer import MotorLayer
from fjmanip.motor.stiffness import LinearStiffness
from fjmanip.outputs import JointSpaceOutput, Output, TaskSpaceOutput
from fjmanip.paper import paper_robot
from fjmanip.plant import flexible_arm
from fjmanip.steppers import native_available

Q_PAPER = np.array([0.3, 1.2])
ENGINE = "compiled" if native_available() else "python"  # the engines agree (tested below)
Q_UR5 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])


def _paper_arm(coupling, gravity=False):
    """The paper's arm with linear springs (k = 500 N·m/rad), J_m = 0.5 kg·m², no friction."""
    motor = MotorLayer(np.full(2, 0.5), LinearStiffness(np.full(2, 500.0)), coupling=coupling)
    return fjmanip.FlexibleJointPlant(paper_robot(gravity=gravity), motor)


def _ur5(gravity=True):
    return flexible_arm("ur5", gravity=gravity)  # coupling "rotor_bodies", linear springs


def _law(plant, omega_c=20.0):
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    im = fjmanip.IdealModel.second_order(plant.n, 10.0, 0.9, 1.0)
    return DynamicFeedbackLinearization.design(plant, out, im, omega_c=omega_c), out, im


def _random_jet(law, rng, scale=1.0):
    N, n = law.order, law.plant.n
    fact = np.array([math.factorial(k) for k in range(N + 1)], dtype=float)
    jet = scale * rng.normal(size=(N + 1, n)) / fact[:, None]
    jet[0] = (Q_UR5 if n == 6 else Q_PAPER) + 0.1 * rng.normal(size=n)
    return jet


def _measurement(q, dq, qm, dqm, x_m, u_m):
    n = q.shape[0]
    return Measurement(0.0, q, dq, qm, dqm, q, dq, np.eye(n), q, x_m, u_m, x_m[:n], x_m[:n] - q)


@pytest.mark.parametrize("arm", ["paper, constant S", "paper, rotor bodies", "UR5, rotor bodies"])
def test_the_flat_map_is_the_plants_own_dynamics(arm):
    """q_m(q, …) and τ(q, …) put into the plant give back the jet's q̈ and the map's q̈_m."""
    plant = _ur5() if arm.startswith("UR5") else _paper_arm(arm.split(", ")[1].replace(
        "constant S", "constant").replace(" ", "_"), gravity=True)  # fmt: skip
    law, _, _ = _law(plant)
    assert law.order == {"paper": 6, "UR5": 10}[arm.split(",")[0]]
    jet = _random_jet(law, np.random.default_rng(4))
    qm, _, tau = law.flat_map(jet)
    ddq, ddqm = plant.accelerations(jet[0], jet[1], qm[0], qm[1], tau[0])
    np.testing.assert_allclose(ddq, 2.0 * jet[2], rtol=1e-9, atol=1e-9 * np.abs(jet[2]).max())
    np.testing.assert_allclose(ddqm, 2.0 * qm[2], rtol=1e-9, atol=1e-9 * np.abs(qm[2]).max())


@pytest.mark.parametrize("arm", ["paper", "UR5"])
def test_newton_recovers_the_jerk_level_signals_from_the_measured_state(arm):
    plant = _ur5() if arm == "UR5" else _paper_arm("constant")
    law, _, _ = _law(plant)
    N, n = law.order, plant.n
    law.reset(LoopDimensions(n=n, m=n, n_m=2 * n, p_m=2 * n, dt=1e-3, samples=1))
    jet = _random_jet(law, np.random.default_rng(6))
    qm, _, _ = law.flat_map(jet)
    fact = np.array([math.factorial(k) for k in range(N + 1)], dtype=float)
    law._xi = jet[4:N] * fact[4:N, None]
    meas = _measurement(jet[0], jet[1], qm[0], qm[1], np.zeros(2 * n), np.zeros(2 * n))
    solved = law._solve(0.0, meas)
    np.testing.assert_allclose(solved[2:4], jet[2:4], rtol=1e-9, atol=1e-9)


def test_without_coupling_the_law_is_spongs_static_one():
    """d = 0: relative degree four, and the sample's τ is Spong's (to his differences' error)."""
    plant = _paper_arm("none", gravity=True)
    law, out, im = _law(plant)
    assert law.order == 4 and law.depth == 0 and law.initial.shape == (0, 2)
    law = DynamicFeedbackLinearization(plant, out, im, law.gains, predict_hold=False)
    spong = FeedbackLinearization.design(plant, out, im, omega_c=20.0)
    dims = LoopDimensions(n=2, m=2, n_m=4, p_m=4, dt=1e-3, samples=1)
    rng = np.random.default_rng(8)
    for _ in range(3):
        law.reset(dims), spong.reset(dims)
        q, dq = Q_PAPER + 0.1 * rng.normal(size=2), rng.normal(size=2)
        qm, dqm = q + 0.01 * rng.normal(size=2), dq + rng.normal(size=2)
        x_m, u_m = rng.normal(size=4), rng.normal(size=4)
        meas = _measurement(q, dq, qm, dqm, x_m, u_m)
        a, b = law(0.0, meas), spong(0.0, meas)
        assert np.abs(a - b).max() < 1e-6 * np.abs(b).max(), (a, b)


def _regulation(plant, dt, duration, omega_c, law_cls=DynamicFeedbackLinearization, task=False):
    """From an initial error at rest, the output's error against the designed decay."""
    n = plant.n
    q0 = Q_UR5 if n == 6 else Q_PAPER
    out = TaskSpaceOutput(("x", "y"), alpha=1.0) if task else JointSpaceOutput(alpha=1.0)
    out.check_square(plant.link)
    im = fjmanip.IdealModel.second_order(n, 10.0, 0.9, 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelCouplingWarning)
        ctrl = law_cls.design(plant, out, im, omega_c=omega_c)
    if law_cls is DynamicFeedbackLinearization:  # the law as derived: the sample's τ
        ctrl = DynamicFeedbackLinearization(plant, out, im, ctrl.gains, predict_hold=False)
    off = 1e-3 * np.resize([1.0, -1.0, 0.5], n)
    x_d = out.evaluate(plant.link, q0, np.zeros(n)).x
    hold = CallableTrajectory(lambda t: (x_d, np.zeros(n)), n)
    loop = build_loop(plant, ctrl, output=out, trajectory=hold, ideal_model=im,
                      duration=duration, dt=dt, q0=q0 + off,
                      qm0=plant.holding_motor_positions(q0 + off))  # fmt: skip
    r = run_loop(loop, ENGINE)
    N = getattr(ctrl, "order", 4)
    A = np.zeros((N, N))
    A[:-1, 1:], A[-1] = np.eye(N - 1), -np.asarray(ctrl.gains)
    e0 = np.zeros((N, n))
    e0[0] = x_d - out.evaluate(plant.link, q0 + off, np.zeros(n)).x
    predicted = np.array([(expm(A * s) @ e0)[0] for s in r.t])
    return np.abs((x_d - r.x) - predicted).max()


@pytest.mark.slow
@pytest.mark.parametrize("space", ["joint space", "task space (x, y)"])
def test_on_the_exact_coupled_model_the_error_decays_as_designed(space):
    """The paper's arm with its constant S: six poles, followed to O(dt); Spong's law is not."""
    plant, task = _paper_arm("constant"), space != "joint space"
    coarse = _regulation(plant, 2e-4, 0.25, 30.0, task=task)
    fine = _regulation(plant, 1e-4, 0.25, 30.0, task=task)
    static = _regulation(plant, 1e-4, 0.25, 30.0, FeedbackLinearization, task=task)
    print(f"{space}: deviation from the designed decay {coarse:.3g} (dt 2e-4), {fine:.3g} "
          f"(dt 1e-4); Spong's static law from its own: {static:.3g}")  # fmt: skip
    assert fine < 1e-6
    assert 1.6 < coarse / fine < 2.4  # first order in dt: the zero-order hold, not the law
    assert static > 100 * fine  # the coupling the static law leaves out


class _Planar(Output):  # an output of the user's own: its series is not known
    dim = 2
    labels = ("x (m)", "y (m)")

    def evaluate(self, link, q, dq):
        return TaskSpaceOutput(("x", "y")).evaluate(link, q, dq)


@pytest.mark.slow
def test_the_hold_s_mean_keeps_a_stiff_drive_tracking_at_a_coarse_period():
    """k = 2000 N·m/rad, J_m = 0.02 kg·m² (ω ≈ 320 rad/s) at 1 kHz, a 0.3 rad sinusoid."""
    motor = MotorLayer(np.full(2, 0.02), LinearStiffness(np.full(2, 2000.0)), coupling="constant")
    plant = fjmanip.FlexibleJointPlant(paper_robot(), motor)
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    im = fjmanip.IdealModel.second_order(2, 10.0, 0.9, 1.0)
    w, a = np.pi, 0.3
    path = CallableTrajectory(
        lambda t: (Q_PAPER + a * np.sin(w * t), np.full(2, a * w * np.cos(w * t))), 2
    )
    errors = {}
    for predict_hold in (True, False):
        law = DynamicFeedbackLinearization(plant, out, im, chain_gains([-10.0] * 6),
                                           predict_hold=predict_hold)  # fmt: skip
        loop = build_loop(plant, law, output=out, trajectory=path, ideal_model=im, duration=3.0,
                          dt=1e-3, q0=Q_PAPER, qm0=Q_PAPER)  # fmt: skip
        r = run_loop(loop, ENGINE)
        late = r.t >= 1.0
        errors[predict_hold] = np.abs(r.x[late] - r.x_m[late, :2]).max()
    print(f"error after 1 s: {errors[True]:.3g} rad with τ half a period ahead, "
          f"{errors[False]:.3g} rad with the sample's τ")  # fmt: skip
    assert errors[True] < 0.1 * errors[False]


def test_a_shifted_jet_is_the_same_polynomial():
    jet = np.random.default_rng(9).normal(size=(7, 2))
    moved = shifted_jet(jet, 0.3)
    for t in (-0.2, 0.1, 0.4):
        np.testing.assert_allclose((t - 0.3) ** np.arange(7) @ moved, t ** np.arange(7) @ jet)


def test_bad_designs_are_refused():
    plant = _paper_arm("constant")
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    im = fjmanip.IdealModel.second_order(2, 10.0, 0.9, 1.0)
    with pytest.raises(ParameterError, match="JointSpaceOutput or a TaskSpaceOutput"):
        DynamicFeedbackLinearization(plant, _Planar(1.0), im, chain_gains([-5.0] * 6))
    with pytest.raises(DimensionError, match="gains"):
        DynamicFeedbackLinearization(plant, out, im, chain_gains([-5.0] * 4))
    with pytest.raises(ParameterError, match="Hurwitz"):
        DynamicFeedbackLinearization(plant, out, im, [1.0, -1.0, 1.0, 1.0, 1.0, 1.0])
    with pytest.raises(ParameterError, match="initial"):
        DynamicFeedbackLinearization(plant, out, im, chain_gains([-5.0] * 6), initial=np.ones(3))
    with pytest.raises(ParameterError, match="omega_c"):
        DynamicFeedbackLinearization.design(plant, out, im, omega_c=-1.0)
    law = DynamicFeedbackLinearization.design(plant, out, im)
    d = law.describe()
    assert d["order"] == 6 and d["coupling_depth"] == 1 and len(d["poles"]) == 6
    assert np.allclose(d["poles"], [[-im.bandwidth, 0.0]] * 6, atol=0.1)  # a sixfold root


ENGINE_CASES = {
    "paper, constant S, joint space": ("paper", "joint", True),
    "paper, constant S, joint space, the sample's τ": ("paper", "joint", False),
    "paper, constant S, (x, y)": ("paper", "xy", True),
    "UR5, rotor bodies, joint space": ("ur5", "joint", True),
    "UR5, rotor bodies, 6-D pose": ("ur5", "pose", True),
}


@pytest.mark.skipif(not native_available(), reason="the compiled core is not built")
@pytest.mark.parametrize("case", list(ENGINE_CASES))
def test_the_compiled_engine_runs_the_same_law(case):
    """Both engines, from an error, under gravity: q, q_m and x agree to 1e-12."""
    arm, space, predict_hold = ENGINE_CASES[case]
    plant = _ur5() if arm == "ur5" else _paper_arm("constant", gravity=True)
    n = plant.n
    q0 = Q_UR5 if arm == "ur5" else Q_PAPER
    if space == "joint":
        out = JointSpaceOutput(alpha=1.0)
    elif space == "xy":
        out = TaskSpaceOutput(("x", "y"), alpha=1.0)
    else:
        rot = plant.link.frame_kinematics(q0, np.zeros(n)).rotation
        out = TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"), alpha=1.0,
                              reference_rotation=rot)  # fmt: skip
    out.check_square(plant.link)
    im = fjmanip.IdealModel.second_order(n, 10.0, 0.9, 1.0)
    x_d = out.evaluate(plant.link, q0, np.zeros(n)).x
    hold = CallableTrajectory(lambda t: (x_d, np.zeros(n)), n)
    off = 2e-3 * np.resize([1.0, -1.0, 0.5], n)
    steps = 40 if arm == "ur5" else 300

    def run(engine):
        gains = chain_gains([-20.0] * (2 * coupling_depth(plant) + 4))
        law = DynamicFeedbackLinearization(plant, out, im, gains, predict_hold=predict_hold)
        loop = build_loop(plant, law, output=out, trajectory=hold, ideal_model=im,
                          duration=steps * 1e-3, dt=1e-3, q0=q0 + off,
                          qm0=plant.holding_motor_positions(q0 + off))  # fmt: skip
        return run_loop(loop, engine), law

    (a, la), (b, lb) = run("python"), run("compiled")
    assert a.metadata["engine"] == "python" and b.metadata["engine"] == "compiled"
    for key in ("q", "qm", "dq", "dqm", "x"):
        scale = max(1.0, float(np.abs(a.signal(key)).max()))
        assert np.abs(a.signal(key) - b.signal(key)).max() <= 1e-12 * scale, key
    assert np.abs(a.x[-1] - x_d).max() < np.abs(a.x[0] - x_d).max()  # the error is moving
    np.testing.assert_allclose(la._xi, lb._xi, rtol=1e-9, atol=1e-9)  # the compensator is back
    assert la.newton_iterations > 0 and lb.newton_iterations > 0
