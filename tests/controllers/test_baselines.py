"""Baseline controllers: each tracks the nominal plant on the paper's arm and on a UR5."""

from __future__ import annotations

import numpy as np
import pytest

import fjmanip
from fjmanip import DMSAC, IdealModel, JointSpaceOutput, PolylineTrajectory
from fjmanip.analysis import polyline_metrics
from fjmanip.controllers import FixedGainComposite, ModelBasedComposite, MotorPDGravity
from fjmanip.controllers.tuning import fast_damping, scaled_dmsac_gains
from fjmanip.errors import DimensionError, ParameterError
from fjmanip.paper import (
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_plant,
    paper_trajectory,
)
from fjmanip.plant import flexible_arm, rigid_limit

Q0 = paper_initial_configuration()


@pytest.fixture(scope="module")
def paper_baselines():
    plant = paper_plant("nominal")
    adaptive = fjmanip.simulate("paper_two_link", paper_controller("dmsac"), duration=20.0, q0=Q0)
    return {
        "fixed_gain": FixedGainComposite.frozen_from(adaptive),
        "motor_pd": MotorPDGravity.design(plant, paper_output(), Q0, omega_c=10.0),
        "model_based": ModelBasedComposite.design(plant, paper_output(), paper_ideal_model(), 35.0),
    }


@pytest.mark.parametrize("name", ["fixed_gain", "motor_pd", "model_based"])
def test_each_baseline_tracks_the_papers_nominal_plant(paper_baselines, name):
    r = fjmanip.simulate("paper_two_link", paper_baselines[name], duration=20.0, q0=Q0)
    m = polyline_metrics(r, paper_trajectory())
    print(f"{name}: RMS path error {m['rms_error_m']:.4f} m, overshoot {m['overshoot_m'][0]:.3f} m")
    assert r.status == "ok" and m["rms_error_m"] < 0.15 and m["max_error_m"] < 0.6


def test_frozen_gains_are_the_adaptive_runs_settled_gains():
    r = fjmanip.simulate("paper_two_link", paper_controller("dsac"), duration=5.0, q0=Q0)
    fixed = FixedGainComposite.frozen_from(r, fraction=0.1)
    np.testing.assert_allclose(np.diag(fixed.K_e), r.controller_log["K_e"][-500:].mean(axis=0))
    np.testing.assert_allclose(fixed.K_x, r.controller_log["K_x"][-500:].mean(axis=0))
    assert fixed.kv.tolist() == [120.0]
    with pytest.raises(ParameterError, match="fraction"):
        FixedGainComposite.frozen_from(r, fraction=0.0)


def test_each_baseline_tracks_a_spatial_arm():
    plant = flexible_arm("ur5")
    out = JointSpaceOutput(alpha=0.5).bind(plant.link)
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    traj = PolylineTrajectory(
        [q0, q0 + np.array([0.3, -0.2, 0.25, 0.3, -0.3, 0.4]), q0], durations=[3.0, 3.0]
    )
    im = IdealModel.second_order(6, 10.0, 0.9, 0.5)
    kw = dict(output=out, trajectory=traj, ideal_model=im, duration=8.0, q0=q0)
    adaptive = fjmanip.simulate(
        plant, DMSAC(scaled_dmsac_gains(plant, out, q0, 2000.0, 5000.0)), **kw
    )
    for c in (
        FixedGainComposite.frozen_from(adaptive),
        MotorPDGravity.design(plant, out, q0, 10.0),
        ModelBasedComposite.design(plant, out, im, fast_damping(plant)),
    ):
        r = fjmanip.simulate(plant, c, **kw)
        e = np.abs(r.x - r.u_m[:, :6])[r.t > 1.0]
        assert r.status == "ok" and e.max() < 0.06, (c.name, e.max())  # moves of 0.2-0.4 rad


def test_model_based_on_a_stiff_exact_model_approaches_rigid_computed_torque():
    """With the exact model and k → ∞ the composite law is rigid computed torque."""
    rigid_errors = []
    for k in (5e3, 5e4, 5e5):
        flex = fjmanip.FlexibleJointPlant(
            paper_plant("nominal").link,
            fjmanip.MotorLayer([1.0, 1.0], fjmanip.LinearStiffness([k, k])),
        )
        runs = []
        for plant in (flex, rigid_limit(flex)):
            c = ModelBasedComposite.design(
                flex, paper_output(), paper_ideal_model(), kv=2.0 * np.sqrt(k)
            )
            runs.append(fjmanip.simulate(plant, c, duration=3.0, q0=Q0, substeps=4,
                                         output=paper_output(), ideal_model=paper_ideal_model(),
                                         trajectory=paper_trajectory()))  # fmt: skip
        rigid_errors.append(np.abs(runs[0].x - runs[1].x).max())
    print("max |x_flexible - x_rigid| (m) for k = 5e3, 5e4, 5e5:", rigid_errors)
    assert rigid_errors[0] > rigid_errors[1] > rigid_errors[2] and rigid_errors[2] < 1e-3
    # and on the rigid plant, computed torque tracks the ideal model almost exactly once
    # the initial velocity mismatch (the ideal model starts at the command's speed) decays
    after = runs[1].t > 1.0
    assert np.abs(runs[1].x - runs[1].x_m[:, :2])[after].max() < 1e-3


def test_baselines_need_a_second_order_ideal_model():
    c = ModelBasedComposite.design(
        paper_plant("nominal"), paper_output(), paper_ideal_model(), 35.0
    )
    A = np.array([[-1.0, 0.0], [0.0, -1.0]])
    odd = IdealModel(A, np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]), np.eye(2))
    with pytest.raises(DimensionError, match="second-order"):
        fjmanip.simulate("paper_two_link", c, ideal_model=odd, duration=0.1, x_m0=[0.0, 0.0])


def test_gravity_compensation_holds_a_ground_arm_and_lets_dmsac_track(tmp_path):
    from fjmanip.controllers import GravityCompensation
    from fjmanip.controllers.tuning import scaled_dmsac_gains

    urdf = fjmanip.write_planar_chain(tmp_path / "g.urdf", [0.5, 0.5], [2.0, 1.0])
    link = fjmanip.load_robot(urdf, gravity=[0.0, -9.81, 0.0])  # in the chain's plane
    plant = fjmanip.FlexibleJointPlant(
        link, fjmanip.MotorLayer([0.05] * 2, fjmanip.LinearStiffness([400.0] * 2))
    )
    q0 = np.array([0.4, 0.6])
    g0 = link.gravity_torque(q0)
    assert np.abs(g0).max() > 10.0  # N·m: gravity matters on this arm
    out, ideal = JointSpaceOutput(alpha=1.0), IdealModel.second_order(2, 4.0, 1.0, 1.0)
    traj = PolylineTrajectory([q0, q0 + np.array([0.2, -0.2])], durations=[2.0])
    kw = dict(output=out, trajectory=traj, ideal_model=ideal, q0=q0, qm0=q0 + g0 / 400.0)
    # from the static equilibrium (motors at q + K^-1 g) the compensated arm stays put
    hold = GravityCompensation(fjmanip.CallableController(lambda t, m: np.zeros(2)), plant)
    r = fjmanip.simulate(plant, hold, duration=1.0, **kw)
    assert np.abs(r.q - q0).max() < 1e-9
    errors = {}
    for comp in (False, True):
        ctrl = DMSAC(scaled_dmsac_gains(plant, out, q0, 20.0, 50.0))
        ctrl = GravityCompensation(ctrl, plant) if comp else ctrl
        run = fjmanip.simulate(plant, ctrl, duration=4.0, **kw)
        errors[comp] = np.abs(run.x - run.u_m[:, :2])[run.t > 2.5].max()
    print("max error after 2.5 s (rad), without / with compensation:", errors)
    assert errors[True] < 0.3 * errors[False]


def _measurement(rng, n, m, n_m, p_m):
    from fjmanip.controllers.base import Measurement

    q, dq = rng.normal(size=n), rng.normal(size=n)
    x, xdot, x_m, u_m = (
        rng.normal(size=m),
        rng.normal(size=m),
        rng.normal(size=n_m),
        rng.normal(size=p_m),
    )
    y, y_m = x + xdot, rng.normal(size=m)
    J = rng.normal(size=(m, n))
    return Measurement(0.0, q, dq, q + 0.01, dq + 0.1, x, xdot, J, y, x_m, u_m, y_m, y_m - y)


@pytest.mark.parametrize("feedforward", [False, True])
def test_fixed_gains_on_decoupled_coordinates_are_the_adaptive_laws_torque(feedforward):
    """Frozen at one call, the adaptive law on y' = T y and the fixed gains through T agree.

    The adaptive law's torque at a call is u = Tᵀ(K_c·r') with the gains K_c it logs there;
    the fixed-gain law given those gains and T must give the same τ (a wrong fold of T
    into K_e, K_x or K_u would not).
    """
    from fjmanip.controllers import DMSACGains, DSACGains
    from fjmanip.controllers.base import LoopDimensions

    rng = np.random.default_rng(7)
    n = m = 3
    n_m = p_m = 2 * m
    T = rng.normal(size=(m, m)) + 2.0 * np.eye(m)
    dims = LoopDimensions(n=n, m=m, n_m=n_m, p_m=p_m, dt=1e-3, samples=4)
    if feedforward:
        g = DSACGains(15.0, 50.0, 0.3, 0.2, 0.4, 0.1, 0.0, 0.0, 0.0, 20.0)
        law = fjmanip.DSAC(g, output_transform=T)
    else:
        law = fjmanip.DMSAC(DMSACGains(15.0, 50.0, 0.0, 20.0), output_transform=T)
    law.reset(dims)
    for _ in range(3):  # let the integral gains move off zero
        law(0.0, _measurement(rng, n, m, n_m, p_m))
    meas = _measurement(rng, n, m, n_m, p_m)
    tau = law(0.0, meas)
    log = law.log()
    fixed = FixedGainComposite(
        log["K_e"][-1], 20.0, log["K_x"][-1] if feedforward else None,
        log["K_u"][-1] if feedforward else None, output_transform=T,
    )  # fmt: skip
    fixed.reset(dims)
    np.testing.assert_allclose(fixed(0.0, meas), tau, rtol=1e-12, atol=1e-12)
    plain = FixedGainComposite(log["K_e"][-1], 20.0, log["K_x"][-1] if feedforward else None,
                               log["K_u"][-1] if feedforward else None)  # fmt: skip
    plain.reset(dims)
    assert np.abs(plain(0.0, meas) - tau).max() > 1e-3  # the transform matters here
    assert fixed.describe()["output_transform"] == T.tolist()


def test_fixed_gains_through_a_transform_are_checked():
    T = np.eye(2)
    with pytest.raises(DimensionError, match="K_e"):
        FixedGainComposite(np.ones((3, 3)), 1.0, output_transform=T)
    with pytest.raises(DimensionError, match="K_x"):
        FixedGainComposite([1.0, 1.0], 1.0, K_x=np.ones((2, 3)), output_transform=T)
    with pytest.raises(ParameterError, match="output_transform"):
        FixedGainComposite([1.0, 1.0], 1.0, output_transform=np.ones((2, 2)))


def test_frozen_from_a_decoupled_gravity_run_keeps_its_coordinates():
    """The planar three-link arm's design decouples its axes and compensates gravity."""
    from fjmanip.arm_run import prepare_arm, run_arm_loop

    run = prepare_arm("planar_three_link", law="dmsac", gravity=True, duration=3.0)
    T = run.design.output_transform
    assert T is not None and np.abs(T - np.diag(np.diag(T))).max() > 1e-3  # a full matrix
    r = run_arm_loop(run)
    fixed = FixedGainComposite.frozen_from(r, sample_time=run.dt)
    np.testing.assert_allclose(fixed.output_transform, T)
    assert fixed.kv.tolist() == r.metadata["controller"]["inner"]["gains"]["kv"]
    with pytest.raises(ParameterError, match="DSAC or DMSAC"):
        FixedGainComposite.frozen_from(
            fjmanip.simulate("paper_two_link", fixed_paper(), duration=0.1)
        )


def fixed_paper():
    return FixedGainComposite([50.0, 50.0], 100.0)
