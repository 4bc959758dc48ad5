"""The compiled engine computes the Python engine's trajectory, on every built-in piece."""

from __future__ import annotations

import numpy as np
import pytest
from engine_agreement import same_run as _same

import fjmanip
from fjmanip.controllers import GravityCompensation
from fjmanip.errors import ControllerError
from fjmanip.loop import PolylineTrajectory, build_loop, run_loop, run_loops
from fjmanip.loop.compiled import compiled_unsupported_reason
from fjmanip.motor import ViscousFriction
from fjmanip.outputs import JointSpaceOutput, TaskSpaceOutput
from fjmanip.paper import (
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_trajectory,
    plant_from_name,
)
from fjmanip.paper.preset import paper_robot
from fjmanip.steppers import native_available

pytestmark = pytest.mark.skipif(not native_available(), reason="compiled extension not built")


def _paper_loop(plant="nominal", law="dsac", duration=3.0, **kw):
    robot = paper_robot()
    defaults = dict(
        output=paper_output(), trajectory=paper_trajectory(), ideal_model=paper_ideal_model(),
        duration=duration, q0=paper_initial_configuration(),
    )  # fmt: skip
    defaults.update(kw)
    return build_loop(plant_from_name(plant, robot), paper_controller(law), **defaults)


def _both(make):
    """Run the loop ``make()`` builds on both engines; (python, compiled) results or errors."""
    out = []
    for engine in ("python", "compiled"):
        try:
            out.append(run_loop(make(), engine))
        except fjmanip.SimulationDiverged as exc:
            out.append(exc)
    return out


@pytest.mark.parametrize("plant", ["nominal", "soft", "nonlinear", "nonlinear:consistent"])
@pytest.mark.parametrize("law", ["dsac", "dmsac"])
def test_paper_plants_and_laws(plant, law):
    a, b = _both(lambda: _paper_loop(plant, law))
    _same(a, b)


@pytest.mark.parametrize(("sensors", "sample_time"), [("motor", 1e-3), ("link", 2e-3)])
def test_motor_side_sensors_controller_hold_and_log_decimation(sensors, sample_time):
    def make():
        ctrl = fjmanip.DMSAC(paper_controller("dmsac").gains, sample_time=sample_time,
                             log_every=3)  # fmt: skip
        loop = _paper_loop(law="dmsac")
        return build_loop(loop.plant, ctrl, output=loop.output, trajectory=loop.trajectory,
                          ideal_model=loop.ideal_model, duration=3.0, q0=loop.z0[:2],
                          sensors=sensors, log_every=5)  # fmt: skip

    a, b = _both(make)
    assert a.metadata["controller_hold"] == round(sample_time / 1e-3)
    _same(a, b)


def test_fixed_gain_baseline_with_feedforward():
    m = 2
    K_x = np.full((m, 4), 0.3)
    K_u = np.array([[0.2, -0.1, 0.0, 0.05], [0.1, 0.0, -0.2, 0.0]])

    def make():
        ctrl = fjmanip.FixedGainComposite([40.0, 30.0], 120.0, K_x, K_u)
        loop = _paper_loop()
        return build_loop(loop.plant, ctrl, output=loop.output, trajectory=loop.trajectory,
                          ideal_model=loop.ideal_model, duration=3.0, q0=loop.z0[:2])  # fmt: skip

    _same(*_both(make))


def test_spatial_arm_six_d_pose_rotor_bodies_viscous_friction():
    plant = fjmanip.flexible_arm("ur5")
    motor = plant.motor
    plant = fjmanip.FlexibleJointPlant(
        plant.link,
        fjmanip.MotorLayer(motor.rotor_inertia, motor.stiffness, ViscousFriction(np.full(6, 0.3)),
                           coupling="rotor_bodies"),
    )  # fmt: skip
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    start = plant.link.frame_kinematics(q0, np.zeros(6))
    out = TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"), reference_rotation=start.rotation)
    x0 = np.concatenate([start.position, np.zeros(3)])
    step = np.array([0.0, 0.05, 0.05, 0.05, 0.0, -0.05])
    traj = PolylineTrajectory([x0, x0 + step], durations=[1.5])
    from fjmanip.controllers.tuning import scaled_dsac_gains

    def make():
        ctrl = fjmanip.DSAC(scaled_dsac_gains(plant, out, q0, 2000.0, 5000.0, 2.0, 5.0))
        ideal = fjmanip.IdealModel.second_order(6, 10.0, 0.9, out.alpha)
        return build_loop(plant, ctrl, output=out, trajectory=traj, ideal_model=ideal,
                          duration=2.0, q0=q0)  # fmt: skip

    _same(*_both(make))


def test_gravity_compensated_dmsac_in_joint_space(tmp_path):
    urdf = fjmanip.write_planar_chain(tmp_path / "g.urdf", [0.5, 0.5], [2.0, 1.0])
    link = fjmanip.load_robot(urdf, gravity=[0.0, -9.81, 0.0])
    plant = fjmanip.FlexibleJointPlant(
        link, fjmanip.MotorLayer([0.05] * 2, fjmanip.LinearStiffness([400.0] * 2))
    )
    q0 = np.array([0.4, 0.6])
    out = JointSpaceOutput(alpha=1.0)
    qm0 = q0 + link.gravity_torque(q0) / 400.0

    def make():
        inner = fjmanip.DMSAC(fjmanip.DMSACGains(200.0, 500.0, 0.5, 2.0))
        return build_loop(plant, GravityCompensation(inner, plant), output=out,
                          trajectory=PolylineTrajectory([q0, q0 + 0.2], durations=[1.0]),
                          ideal_model=fjmanip.IdealModel.second_order(2, 4.0, 1.0, 1.0),
                          duration=2.0, q0=q0, qm0=qm0)  # fmt: skip

    _same(*_both(make))


def _diverging(rate_factor=100.0, duration=5.0, limit=1e6, zero=False):
    from fjmanip.paper import paper_dsac_gains

    g = paper_dsac_gains().to_dict()
    for key in ("gamma_pe", "gamma_ie"):
        g[key] = [v * rate_factor for v in g[key]]
    ctrl = (
        fjmanip.FixedGainComposite([0.0, 0.0], 0.0)
        if zero
        else fjmanip.DSAC(fjmanip.DSACGains(**g))
    )
    loop = _paper_loop(duration=duration)
    return build_loop(loop.plant, ctrl, output=loop.output, trajectory=loop.trajectory,
                      ideal_model=loop.ideal_model, duration=duration, q0=loop.z0[:2],
                      divergence_limit=limit)  # fmt: skip


@pytest.mark.parametrize(
    ("kw", "quantity"),
    [({}, "tau"), ({"zero": True, "limit": 0.5}, "q[")],  # the torque, or a state entry
)
def test_a_diverging_run_stops_at_the_same_sample_with_the_same_partial_result(kw, quantity):
    a, b = _both(lambda: _diverging(**kw))
    assert isinstance(a, fjmanip.SimulationDiverged) and isinstance(b, fjmanip.SimulationDiverged)
    assert a.time == b.time and a.quantity == b.quantity and a.quantity.startswith(quantity)
    assert a.value == pytest.approx(b.value, rel=1e-9)
    assert len(a.result) == len(b.result) > 0
    _same(a.result, b.result, tol=1e-9, tol_torque=1e-6)
    assert b.result.status == "diverged" and b.result.metadata["engine"] == "compiled"


def test_auto_picks_compiled_and_says_why_not_otherwise():
    r = run_loop(_paper_loop(duration=0.5))
    assert r.metadata["engine"] == "compiled" and r.metadata["engine_reason"] == "first choice"
    loop = _paper_loop(duration=0.5)
    user = build_loop(loop.plant, lambda t, m: np.zeros(2), output=loop.output,
                      trajectory=loop.trajectory, ideal_model=loop.ideal_model, duration=0.5,
                      q0=loop.z0[:2])  # fmt: skip
    assert "not built in" in compiled_unsupported_reason(user)
    r = run_loop(user)
    assert r.metadata["engine"] == "python"
    assert r.metadata["engine_reason"].startswith("not compiled: controller")
    numpy = _paper_loop(duration=0.5, backend="numpy")
    assert run_loop(numpy).metadata["engine"] == "python"


def test_run_loops_in_order_with_each_failure_its_own():
    bad = _diverging(duration=2.0)
    loops = [_paper_loop(duration=1.0, law=law) for law in ("dsac", "dmsac")]
    out = run_loops([loops[0], bad, loops[1]], workers=2)
    assert isinstance(out[1], fjmanip.SimulationDiverged) and out[1].result is not None
    for got, law in zip((out[0], out[2]), ("dsac", "dmsac"), strict=True):
        alone = run_loop(_paper_loop(duration=1.0, law=law))
        assert np.array_equal(got.q, alone.q)
    twice = run_loops([loops[0], loops[0]], workers=2)  # the same loop twice runs on a copy
    assert np.array_equal(twice[0].q, twice[1].q)
    assert fjmanip.simulate_many([_paper_loop(duration=0.2)])[0].status == "ok"


@pytest.mark.parametrize("which", ["model_based", "motor_pd"])
@pytest.mark.parametrize("output", ["task", "joint"])
def test_model_based_baselines(which, output):
    from fjmanip.controllers import ModelBasedComposite, MotorPDGravity

    robot = paper_robot()
    plant = plant_from_name("nominal", robot)
    q0 = paper_initial_configuration()
    out = paper_output() if output == "task" else JointSpaceOutput(alpha=0.5).bind(robot)
    ideal = (
        paper_ideal_model()
        if output == "task"
        else fjmanip.IdealModel.second_order(2, 10.0, 0.9, 0.5)
    )
    x0 = out.position(robot, q0)
    traj = (
        paper_trajectory()
        if output == "task"
        else PolylineTrajectory([x0, x0 + np.array([0.2, -0.1])], durations=[1.5])
    )

    def make():
        if which == "model_based":
            ctrl = ModelBasedComposite.design(plant, out, ideal, kv=120.0)
        else:
            ctrl = MotorPDGravity.design(plant, out, q0, omega_c=10.0)
        return build_loop(plant, ctrl, output=out, trajectory=traj, ideal_model=ideal,
                          duration=2.0, q0=q0)  # fmt: skip

    a, b = _both(make)
    # the model-based law's J̇q̇ is a forward difference (h = 1e-7) that turns 1e-16
    # differences in J into 1e-9 in J̇q̇: its states agree to 1e-9, the others' to 1e-12
    noisy = (which, output) == ("model_based", "task")
    _same(a, b, tol=1e-9 if noisy else 1e-12, tol_torque=1e-8 if noisy else 1e-9)


def test_a_failing_law_stops_both_engines_at_the_same_sample():
    """MotorPD's inverse kinematics fails where a lightly damped ideal model leaves the reach."""
    from fjmanip.controllers import MotorPDGravity

    robot = paper_robot()
    plant, q0, out = (
        plant_from_name("nominal", robot),
        paper_initial_configuration(),
        paper_output(),
    )
    x0 = out.position(robot, q0)
    traj = PolylineTrajectory([x0, [8.95, 0.0]], durations=[1.0])  # the reach is 9 m
    ideal = fjmanip.IdealModel.second_order(2, 10.0, 0.1, out.alpha)  # overshoots past it

    def make():
        return build_loop(plant, MotorPDGravity.design(plant, out, q0, omega_c=10.0), output=out,
                          trajectory=traj, ideal_model=ideal, duration=2.0, q0=q0)  # fmt: skip

    errors = []
    for engine in ("python", "compiled"):
        with pytest.raises(ControllerError, match="inverse kinematics did not converge"):
            try:
                run_loop(make(), engine)
            except ControllerError as exc:
                errors.append(exc)
                raise
    a, b = errors
    assert a.time == b.time and len(a.result) == len(b.result) > 0
    assert b.result.status == "failed" and b.result.metadata["engine"] == "compiled"
    _same(a.result, b.result)


@pytest.mark.parametrize("law", ["dsac", "dmsac"])
def test_decoupled_axes_output_transform(law):
    """The adaptive laws on y' = T y (a full, non-symmetric T) are the same compiled."""
    T = np.array([[1.3, -0.4], [0.25, 0.8]])

    def make():
        gains = paper_controller(law).gains
        cls = fjmanip.DSAC if law == "dsac" else fjmanip.DMSAC
        loop = _paper_loop(law=law)
        return build_loop(loop.plant, cls(gains, output_transform=T), output=loop.output,
                          trajectory=loop.trajectory, ideal_model=loop.ideal_model,
                          duration=3.0, q0=paper_initial_configuration())  # fmt: skip

    a, b = _both(make)
    _same(a, b)
    plain = run_loop(_paper_loop(law=law), "compiled")
    assert np.abs(plain.q - b.q).max() > 1e-3  # the transform changes the law


def test_output_transform_is_checked():
    gains = paper_controller("dmsac").gains
    for bad in (np.ones((2, 3)), np.ones((2, 2)), [[np.nan, 0.0], [0.0, 1.0]]):
        with pytest.raises(fjmanip.errors.ParameterError, match="output_transform"):
            fjmanip.DMSAC(gains, output_transform=bad)
    loop = _paper_loop(law="dmsac")
    ctrl = fjmanip.DMSAC(gains, output_transform=np.eye(3))
    with pytest.raises(fjmanip.errors.DimensionError, match="output_transform"):
        run_loop(build_loop(loop.plant, ctrl, output=loop.output, trajectory=loop.trajectory,
                            ideal_model=loop.ideal_model, duration=0.01,
                            q0=paper_initial_configuration()))  # fmt: skip


def _same_base(a, b, tol=1e-12):
    """The free base's pose and twist to ``tol`` as well."""
    for key in ("base_pose", "base_twist"):
        assert np.abs(a.signal(key) - b.signal(key)).max() <= tol, key


@pytest.mark.parametrize("coupling", ["none", "rotor_bodies"])
@pytest.mark.parametrize("law", ["dsac", "dmsac"])
def test_free_floating_paper_arm(coupling, law):
    import dataclasses

    from fjmanip.plant import FreeFloatingPlant

    def make():
        loop = _paper_loop(law=law)
        p = loop.plant
        plant = FreeFloatingPlant(p.link, dataclasses.replace(p.motor, coupling=coupling))
        return build_loop(plant, paper_controller(law), output=loop.output,
                          trajectory=loop.trajectory, ideal_model=loop.ideal_model,
                          duration=3.0, q0=loop.z0[:2])  # fmt: skip

    a, b = _both(make)
    assert b.metadata["backend"] == "lie"
    _same(a, b)
    _same_base(a, b)
    plant = make().plant
    for r in (a, b):  # zero momentum kept by both, to the integrator's accuracy
        p0 = plant.momentum(r.states([0])[0])
        p1 = plant.momentum(r.states([len(r) - 1])[0])
        assert np.abs(p1 - p0).max() < 1e-9


@pytest.mark.parametrize("output", ["joint", "pose"])
def test_free_floating_ur5_rotor_bodies(output):
    from fjmanip.controllers.tuning import scaled_dsac_gains
    from fjmanip.plant import FreeFloatingPlant

    base = fjmanip.flexible_arm("ur5")
    link = fjmanip.load_robot("ur5", gravity=False)
    m = base.motor
    motor = fjmanip.MotorLayer(m.rotor_inertia, m.stiffness, ViscousFriction(np.full(6, 0.3)),
                               coupling="rotor_bodies")  # fmt: skip
    plant = FreeFloatingPlant(link, motor)
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    kin = plant.kinematics_at(q0)
    if output == "joint":
        out, x0 = JointSpaceOutput(), q0
        step = np.array([0.1, -0.1, 0.1, 0.0, 0.1, -0.1])
    else:
        pos, rot, _ = kin.frame_jacobian(q0)
        out = TaskSpaceOutput(("x", "y", "z", "rx", "ry", "rz"), reference_rotation=rot)
        x0, step = np.concatenate([pos, np.zeros(3)]), np.array([0.0, 0.03, 0.03, 0.05, 0, -0.05])
    traj = PolylineTrajectory([x0, x0 + step], durations=[1.5])

    def make():
        ctrl = fjmanip.DSAC(scaled_dsac_gains(plant, out.bind(link) if output == "joint" else out,
                                              q0, 2000.0, 5000.0, 2.0, 5.0))  # fmt: skip
        ideal = fjmanip.IdealModel.second_order(6, 10.0, 0.9, out.alpha)
        return build_loop(plant, ctrl, output=out, trajectory=traj, ideal_model=ideal,
                          duration=2.0, q0=q0)  # fmt: skip

    a, b = _both(make)
    assert b.metadata["engine"] == "compiled"
    _same(a, b)
    _same_base(a, b)


def test_free_floating_baselines_stay_on_the_python_engine():
    import dataclasses

    from fjmanip.plant import FreeFloatingPlant

    loop = _paper_loop()
    p = loop.plant
    plant = FreeFloatingPlant(p.link, dataclasses.replace(p.motor, coupling="none"))
    ctrl = fjmanip.MotorPDGravity(plant, loop.output, kp=[100.0, 100.0], kd=[10.0, 10.0])
    free = build_loop(plant, ctrl, output=loop.output, trajectory=loop.trajectory,
                      ideal_model=loop.ideal_model, duration=1.0, q0=loop.z0[:2])  # fmt: skip
    assert "free-floating" in compiled_unsupported_reason(free)


def test_a_free_base_that_drifts_past_the_limit_is_named_the_same_on_both_engines():
    import dataclasses

    from fjmanip.plant import FreeFloatingPlant

    def make():
        loop = _diverging(zero=True, limit=0.3, duration=3.0)
        p = loop.plant
        plant = FreeFloatingPlant(p.link, dataclasses.replace(p.motor, coupling="none"))
        return build_loop(plant, loop.controller, output=loop.output, trajectory=loop.trajectory,
                          ideal_model=loop.ideal_model, duration=3.0, q0=loop.z0[:2],
                          divergence_limit=0.3)  # fmt: skip

    a, b = _both(make)
    assert isinstance(a, fjmanip.SimulationDiverged) and isinstance(b, fjmanip.SimulationDiverged)
    assert a.time == b.time and a.quantity == b.quantity
    assert len(a.result) == len(b.result) > 0
    _same(a.result, b.result, tol=1e-9, tol_torque=1e-6)
    from fjmanip.loop.divergence import state_entry

    assert [state_entry(i, 2) for i in (0, 3, 7, 8, 14, 15, 20)] == [
        "q[0]", "qm[1]", "dqm[1]", "base_pose[0]", "base_pose[6]", "base_twist[0]",
        "base_twist[5]",
    ]  # fmt: skip


@pytest.mark.parametrize("base", ["fixed", "free-floating"])
def test_the_singularity_check_gets_the_outputs_jacobians_from_the_compiled_loop(base, monkeypatch):
    """The compiled J_y at logged states (J* at each sample's base pose on a free base)
    equals the Python output evaluated on the plant's kinematics at those states."""
    from fjmanip.loop import compiled

    seen = {}

    def spy(output, link, result, jacobians=None, kinematics=None, **kw):
        seen.update(output=output, result=result, jac=jacobians, kin=kinematics)

    monkeypatch.setattr(compiled, "warn_on_singularities", spy)
    r = fjmanip.simulate("paper_two_link", paper_controller("dsac"), duration=0.5, base=base)
    assert r.metadata["engine"] == "compiled" and seen["result"] is r
    idx = np.arange(0, len(r), 37)
    zero = np.zeros(2)
    expected = [seen["output"].evaluate(seen["kin"](i), r.q[i], zero).jacobian for i in idx]
    assert np.abs(seen["jac"](idx) - np.array(expected)).max() <= 1e-10
