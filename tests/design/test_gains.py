"""The gain design: its predictions against independent computations, and its checks."""

import numpy as np
import pytest
import scipy.signal

import fjmanip
from fjmanip.analysis import frozen_gain_loop
from fjmanip.design import (
    controller_for,
    design_gains,
    predict_gains,
    predicted_errors,
    slow_loop,
    tracking_errors,
)
from fjmanip.design.decoupled import path_configurations
from fjmanip.errors import ParameterError
from fjmanip.loop import HarmonicTrajectory
from fjmanip.outputs import JointSpaceOutput
from fjmanip.plant.representative import representative_motor_layer


@pytest.fixture
def chain(tmp_path):
    def make(n, coupling="none"):
        urdf = fjmanip.write_planar_chain(
            tmp_path / f"c{n}.urdf", [0.4] * n, list(np.linspace(2.0, 0.5, n))
        )
        link = fjmanip.load_robot(urdf)
        return fjmanip.FlexibleJointPlant(link, representative_motor_layer(link, coupling=coupling))

    return make


def test_predicted_errors_match_an_independent_lsim():
    traj = HarmonicTrajectory([0.0, 0.0], [0.3, -0.2], period=6.0)
    kappa, alpha, T = 7.0, 1.5, 9.0
    pred = predicted_errors(traj, kappa, alpha, T)
    t = np.linspace(0.0, T, 4001)
    acc = np.gradient(traj.evaluate_many(t)[1], t, axis=0)
    sys_x = scipy.signal.lti([1.0], [1.0, kappa, kappa * alpha])
    sys_y = scipy.signal.lti([1.0, alpha], [1.0, kappa, kappa * alpha])
    for a in range(2):
        ex = scipy.signal.lsim(sys_x, acc[:, a], t)[1]
        ey = scipy.signal.lsim(sys_y, acc[:, a], t)[1]
        assert pred["e_x_rms"][a] == pytest.approx(np.sqrt(np.mean(ex**2)), rel=2e-3)
        assert pred["e_y_rms"][a] == pytest.approx(np.sqrt(np.mean(ey**2)), rel=2e-3)


def test_frozen_loop_of_one_flexible_joint_matches_its_characteristic_polynomial(tmp_path):
    link = fjmanip.load_robot(fjmanip.write_planar_chain(tmp_path / "one.urdf", [0.8], [1.5]))
    jm, k, K, kv, alpha = 0.2, 300.0, 4.0, 1.5, 0.7
    plant = fjmanip.FlexibleJointPlant(link, fjmanip.MotorLayer([jm], fjmanip.LinearStiffness([k])))
    M = float(link.mass_matrix(np.zeros(1))[0, 0])
    # M q'' = k (qm - q); jm qm'' = -k (qm - q) + tau; tau = -K (alpha q + q') + kv (q' - qm')
    A = np.array(
        [
            [0, 0, 1, 0],
            [0, 0, 0, 1],
            [-k / M, k / M, 0, 0],
            [(k - K * alpha) / jm, -k / jm, (kv - K) / jm, -kv / jm],
        ]
    )
    expected = np.sort_complex(np.linalg.eigvals(A))
    out = JointSpaceOutput(alpha=alpha).bind(link)
    rep = frozen_gain_loop(plant, out, [0.0], [K], [kv], dt=1e-3)
    assert np.allclose(np.sort_complex(rep.eigenvalues), expected, atol=1e-5)
    assert rep.stable == bool(np.all(expected.real < 0))


def test_geared_rotors_as_rotor_bodies_make_the_fast_term_destabilise(chain):
    """The reason the representative motor layer has no rotor-link coupling."""
    plant = chain(5, coupling="rotor_bodies")
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    q = np.zeros(5)
    jm, k = plant.motor.rotor_inertia, plant.motor.stiffness.tangent_stiffness(q)
    rep = frozen_gain_loop(plant, out, q, np.zeros(5), 2 * 0.7 * np.sqrt(k * jm))
    assert rep.fast_max_real(above=1.0) > 500.0
    ideal = fjmanip.IdealModel.second_order(5, 10.0, 0.9, 1.0)
    with pytest.raises(ParameterError, match="coupling = 'none' in the --motor file"):
        slow_loop(plant, out, q, dt=1e-3, ideal_model=ideal)
    uncoupled = chain(5)
    slow = slow_loop(uncoupled, out, q, dt=1e-3, ideal_model=ideal)
    assert slow["frozen_loop_gain_margin"] >= 2.0 and slow["kappa_1_s"] > 0


def test_the_design_flags_a_mode_beyond_the_sampling_limit():
    link = fjmanip.load_robot("xarm7")
    plant = fjmanip.FlexibleJointPlant(
        link, fjmanip.MotorLayer([0.1] * 7, fjmanip.LinearStiffness([2000.0] * 7))
    )
    out = JointSpaceOutput().bind(link)
    ideal = fjmanip.IdealModel.second_order(7, 10.0, 0.9, 1.0)
    # at 1 kHz the fast term cannot act on the 3.8 krad/s mode: refused, with the numbers
    with pytest.raises(ParameterError, match=r"beyond pi/dt = 3142 rad/s.*raise the control"):
        slow_loop(plant, out, np.zeros(7), dt=1e-3, ideal_model=ideal)
    slow = slow_loop(plant, out, np.zeros(7), dt=1e-4, ideal_model=ideal)  # at 10 kHz
    assert slow["fastest_mode_rad_s"] < slow["nyquist_rad_s"] and not slow["flags"]
    assert slow["sampled_radius"] < 1.0


def test_design_is_deterministic_verified_and_reports_its_runs(chain):
    plant = chain(2)
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    q0 = np.array([0.3, 0.5])
    traj = HarmonicTrajectory(q0, [0.3, -0.3], period=16.0)
    ideal = fjmanip.IdealModel.second_order(2, 10.0, 0.9, 1.0)
    kw = dict(q0=q0, duration=10.0)
    a = design_gains(plant, out, traj, ideal, "dmsac", **kw)
    b = design_gains(plant, out, traj, ideal, "dmsac", **kw)
    assert a.to_dict() == b.to_dict()
    assert a.predicted["verified"] and a.refinement[-1]["status"] == "ok"
    assert a.predicted["epsilon"] < 0.5 and a.predicted["frozen_loop_gain_margin"] >= 2
    run = fjmanip.simulate(plant, controller_for(a), output=out, trajectory=traj,
                           ideal_model=ideal, duration=10.0, q0=q0)  # fmt: skip
    err = tracking_errors(run)
    assert np.all(err["rms_share"] <= 0.04)
    assert np.allclose(err["rms_share"], a.refinement[-1]["rms_share"], rtol=1e-9)


def test_refinement_cuts_rates_after_a_divergence(chain):
    plant = chain(2)
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    q0 = np.array([0.3, 0.5])
    traj = HarmonicTrajectory(q0, [0.3, -0.3], period=16.0)
    ideal = fjmanip.IdealModel.second_order(2, 10.0, 0.9, 1.0)
    kw = dict(q0=q0, duration=6.0)
    one = design_gains(plant, out, traj, ideal, "dsac", max_iterations=1, **kw)
    path = path_configurations(plant, out, traj, q0, 6.0)[1:]  # what the design checks
    base = predict_gains(plant, out, traj, ideal, "dsac", dt=1e-3, path=path, **kw)
    assert one.to_dict()["gains"] == base.to_dict()["gains"]  # the prediction, run once
    d = design_gains(plant, out, traj, ideal, "dsac", scale=1e4, max_iterations=3, **kw)
    first = d.refinement[0]
    assert first["status"] == "diverged" and first["change"].startswith("diverged")
    assert np.all(np.array(d.refinement[1]["rate_scale"]) < 1e4)


def test_refinement_step_is_sized_by_the_miss_and_backs_off_half_way():
    from fjmanip.design.refine import MAX_RATE_STEP, next_rate_scale

    one, rho = np.ones(3), np.array([0.2, 0.2, 1.5])
    share = np.array([0.02, 0.12, 0.30])  # axis 2 has no room left (rho >= 1)
    new, change = next_rate_scale(one, None, False, share, rho, 0.04)
    assert new.tolist() == [1.0, 9.0, 1.0] and "share / target" in change
    huge, _ = next_rate_scale(one, None, False, np.array([0.5, 0.05, 0.0]), rho * 0, 0.04)
    assert huge.tolist() == [MAX_RATE_STEP, 2.0, 1.0]  # clipped to [2, MAX_RATE_STEP]
    # a divergence after a stable run: half-way back in log, on the axes that moved only
    back, change = next_rate_scale(np.array([1.0, 64.0, 4.0]), np.array([1.0, 1.0, 4.0]),
                                   True, share, rho, 0.04)  # fmt: skip
    assert np.allclose(back, [1.0, 8.0, 4.0]) and "half-way" in change
    # a first run that diverged: / 4 on the axes near their limit
    cut, _ = next_rate_scale(one, None, True, share, rho, 0.04)
    assert cut.tolist() == [1.0, 1.0, 0.25]
    assert next_rate_scale(one, None, False, share * 0, rho, 0.04)[1] == "verified"
    assert next_rate_scale(one, None, False, share, np.full(3, 2.0), 0.04)[1] == "none"


def test_coupled_errors_equal_the_axis_prediction_where_the_inertia_is_constant(chain):
    from fjmanip.design import coupled_errors
    from fjmanip.design.decoupled import path_configurations

    plant = chain(2)
    out = JointSpaceOutput(alpha=1.0).bind(plant.link)
    q0 = np.array([0.3, 0.5])
    # only joint 1 moves: H(q) depends on q2 alone, so T CB(q) T^T = I along the path
    traj = HarmonicTrajectory(q0, [0.3, 0.0], period=8.0)
    configs = path_configurations(plant, out, traj, q0, 8.0)
    both = coupled_errors(plant, out, traj, configs, 5.0, 12.0)
    own = predicted_errors(traj, 5.0, 1.0, 12.0)
    assert np.allclose(both["e_x_rms"], own["e_x_rms"], rtol=1e-9, atol=1e-15)
    # both joints moving: H varies, and the coupled prediction departs from the axis one
    traj2 = HarmonicTrajectory(q0, [0.3, -0.6], period=8.0)
    configs2 = path_configurations(plant, out, traj2, q0, 8.0)
    both2 = coupled_errors(plant, out, traj2, configs2, 5.0, 12.0)["e_x_rms"]
    own2 = predicted_errors(traj2, 5.0, 1.0, 12.0)["e_x_rms"]
    assert not np.allclose(both2, own2, rtol=1e-3)
    assert np.all(both2 < 3 * own2) and np.all(both2 > own2 / 3)  # same order


def test_a_light_wrist_axis_is_predicted_to_be_pushed_by_the_heavy_ones():
    from fjmanip.design import coupled_errors, fitted_demo, start_configuration
    from fjmanip.design.decoupled import path_configurations
    from fjmanip.outputs import TaskSpaceOutput

    link = fjmanip.load_robot("ur10")
    plant = fjmanip.FlexibleJointPlant(link, representative_motor_layer(link))
    out = TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"))
    q0 = start_configuration(link, out)
    rot = link.frame_kinematics(q0, np.zeros(6), out.frame).rotation
    out = TaskSpaceOutput(out.components, out.frame, out.alpha, reference_rotation=rot)
    plain = fitted_demo(link, out, q0, 7.0)
    fitted = fitted_demo(link, out, q0, 7.0, plant=plant)
    configs = path_configurations(plant, out, plain, q0, plain.period)
    both = coupled_errors(plant, out, plain, configs, 7.0, 1.5 * plain.period)
    own = predicted_errors(plain, 7.0, out.alpha, 1.5 * plain.period)
    assert both["e_x_rms"][5] > 10 * own["e_x_rms"][5]  # rz, the wrist-3 rotation
    assert fitted.period > plain.period  # the demo slows down for it
