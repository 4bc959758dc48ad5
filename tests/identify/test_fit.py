"""Recovery: logs simulated from a known drive, with encoder counts and noise, fitted back."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import V_EPS, measured, run

import fjmanip
from fjmanip.errors import ParameterError
from fjmanip.identify import identify, validate
from fjmanip.identify.excitation import FourierExcitation

TRUE = {
    "rotor_inertia": 0.0021, "stiffness": 1.61, "damping": 0.002,
    "motor_coulomb_pos": 0.006, "motor_coulomb_neg": 0.006, "motor_viscous_pos": 0.004,
    "motor_viscous_neg": 0.004, "link_coulomb_pos": 0.004, "link_coulomb_neg": 0.005,
    "link_viscous_pos": 0.002, "link_viscous_neg": 0.003,
}  # fmt: skip
ELEMENTS = ("damping", "friction", "motor_friction")


def _errors(joint_fit, truth):
    return {k: abs(joint_fit.values[k] - v) / v for k, v in truth.items()}


@pytest.fixture(scope="module")
def fitted(rotflex, truth, rich):
    log = measured(run(rotflex, truth, rich, 20.0), seed=1)
    return identify([log], rotflex, ELEMENTS, cutoff=10.0, v_eps=V_EPS)


def test_a_single_joint_is_recovered_within_the_stated_tolerances(fitted):
    """Stiffness and rotor inertia within 2 %, friction levels within 5 % (4096-count
    encoders, 1 mN·m torque noise); damping, a small term here, within 25 %."""
    j = fitted.joints[0]
    assert fitted.identified and not j.unidentifiable
    err = _errors(j, TRUE)
    print({k: f"{100 * e:.2f} %" for k, e in err.items()})
    assert err["stiffness"] < 0.02 and err["rotor_inertia"] < 0.02
    for k in TRUE:
        if "coulomb" in k or "viscous" in k:
            assert err[k] < 0.05, k
    assert err["damping"] < 0.25
    # and the standard errors are honest: every estimate within four of them of the truth
    for k, v in TRUE.items():
        assert abs(j.values[k] - v) < 4 * j.stderr[k], k


def test_the_truth_lies_within_three_standard_errors_at_1khz(fitted):
    """The error bars hold the derivative filter's bias (refits at other cut-offs)."""
    j = fitted.joints[0]
    assert fitted.systematic_cutoffs == [5.0, 20.0]
    for k, v in TRUE.items():
        assert abs(j.values[k] - v) <= 3.0 * j.stderr[k], (k, j.values[k], j.stderr[k])
        assert j.stderr[k] >= j.statistical[k] and j.systematic[k] > 0.0, k
    # and the bars stay useful: stiffness and rotor inertia to better than 2 %
    for k in ("stiffness", "rotor_inertia"):
        assert j.stderr[k] < 0.02 * TRUE[k], k


def test_a_stiff_spring_biased_by_the_filter_is_still_within_three_errors(rotflex, truth, rich):
    """k = 37.5 N·m/rad at 1 kHz, cut-off 10 Hz: the filter's bias is most of the error bar."""
    from fjmanip.motor import LinearStiffness

    stiff = truth.replace(stiffness=LinearStiffness([37.5]))
    log = measured(run(rotflex, stiff, rich, 20.0), seed=1)
    j = identify([log], rotflex, ELEMENTS, cutoff=10.0, v_eps=V_EPS).joints[0]
    for k, v in (("stiffness", 37.5), ("rotor_inertia", 0.0021)):
        assert abs(j.values[k] - v) <= 3.0 * j.stderr[k], (k, j.values[k], j.stderr[k])
        assert j.systematic[k] > j.statistical[k]
    # the noise's error bar alone would put the truth many of them away
    assert abs(j.values["stiffness"] - 37.5) > 3.0 * j.statistical["stiffness"]


def test_the_fit_is_exact_on_a_clean_log(rotflex, truth, rich):
    """Without counts and noise the method itself leaves no bias (to 0.1 %)."""
    from fjmanip.identify import log_from_result

    log = log_from_result(run(rotflex, truth, rich, 20.0))
    j = identify([log], rotflex, ELEMENTS, cutoff=10.0, v_eps=V_EPS).joints[0]
    assert max(_errors(j, TRUE).values()) < 1e-3


def test_a_held_out_excitation_is_predicted(fitted, rotflex, truth):
    other = FourierExcitation(np.zeros(1), np.array([[0.7, 0.4]]), np.array([[-0.5, 0.3]]), 4.0)
    log = measured(run(rotflex, truth, other, 12.0), seed=2)
    v = validate(fitted, log, rotflex, horizon=1.0)
    print(v)
    # over 1 s open-loop windows the link follows the logged one to a few mrad, where the
    # link itself moves by tenths of a radian; the inverse model predicts the torque
    assert v["link_rms_error_rad"][0] < 0.01 * v["link_rms_motion_rad"][0]
    assert v["torque_rms_error_Nm"][0] < 0.05 * v["torque_rms_Nm"][0]


def test_validation_ranks_the_truth_above_a_perturbed_drive(fitted, rotflex, truth):
    """Windows start from the measured state: the model, not the start, sets the error."""
    import copy

    other = FourierExcitation(np.zeros(1), np.array([[0.7, 0.4]]), np.array([[-0.5, 0.3]]), 4.0)
    log = measured(run(rotflex, truth, other, 12.0), seed=2)

    def with_values(scale):
        fit = copy.deepcopy(fitted)
        fit.joints[0].values.update({k: scale * v for k, v in TRUE.items()})
        return validate(fit, log, rotflex, horizon=1.0)["link_rms_error_rad"][0]

    exact, perturbed = with_values(1.0), with_values(1.1)
    print(f"link RMS error: truth {exact:.3g} rad, 10 % perturbed {perturbed:.3g} rad")
    assert perturbed > 2.0 * exact


def test_a_poor_excitation_is_flagged_not_reported(rotflex, truth):
    """One slow, small sinusoid: the deflection stays near the link encoder's count."""
    poor = FourierExcitation(np.zeros(1), np.array([[0.06]]), np.zeros((1, 1)), 5.0)
    fit = identify([measured(run(rotflex, truth, poor, 20.0), seed=3)], rotflex, ELEMENTS,
                   cutoff=10.0, v_eps=V_EPS)  # fmt: skip
    j = fit.joints[0]
    assert not fit.identified and j.unidentifiable
    assert all(j.values[k] is None for k in j.unidentifiable)
    assert all(k in j.why for k in j.unidentifiable)
    with pytest.raises(ParameterError, match="identified"):
        fit.motor_layer()
    report = fit.report()
    assert report["identified"] is False and report["joints"][0]["unidentifiable"]


def test_backlash_is_recovered_within_10_percent(rotflex, truth, rich):
    motor = truth.replace(backlash=0.01)
    log = measured(run(rotflex, motor, rich, 20.0), seed=4)
    fit = identify([log], rotflex, (*ELEMENTS, "backlash"), cutoff=10.0, v_eps=V_EPS)
    j = fit.joints[0]
    assert fit.identified
    assert abs(j.values["backlash"] - 0.01) < 0.1 * 0.01
    assert abs(j.values["stiffness"] - 1.61) < 0.02 * 1.61


def test_a_spatial_arm_is_recovered_joint_by_joint():
    """UR5 (gravity off) with a representative drive and friction on both sides.

    Its stiff joints deflect by milliradians, so the stated encoders are an industrial
    arm's 17-bit ones (the motors' behind N = 100), with 1 mN·m of torque noise.
    """
    from fjmanip.identify import log_from_result
    from fjmanip.motor import CoulombViscousFriction
    from fjmanip.plant import representative_motor_layer

    link = fjmanip.load_robot("ur5")
    base = representative_motor_layer(link)
    k = np.asarray(base.stiffness.k)
    size = k / k.max()  # friction levels of the joints' size, N·m
    motor = base.replace(
        friction=CoulombViscousFriction(2 * size + 0.2, 2.4 * size + 0.2, 3 * size + 0.1,
                                        2.5 * size + 0.1, V_EPS),
        motor_friction=CoulombViscousFriction(3 * size + 0.3, 3 * size + 0.3, 2 * size + 0.1,
                                              2 * size + 0.1, V_EPS),
    )  # fmt: skip
    rng = np.random.default_rng(0)
    traj = FourierExcitation(np.zeros(6), rng.uniform(-0.3, 0.3, (6, 3)),
                             rng.uniform(-0.3, 0.3, (6, 3)), 6.0)  # fmt: skip
    jm = np.asarray(motor.rotor_inertia)
    res = run(link, motor, traj, 18.0, kp=400.0 * jm / jm.max(), kd=40.0 * jm / jm.max())
    assert res.status == "ok"
    log = log_from_result(res, encoder_resolution=2 * np.pi / 2**17, torque_noise=1e-3,
                          gear_ratio=100.0, seed=5)  # fmt: skip
    fit = identify([log], link, ("friction", "motor_friction"), cutoff=10.0, v_eps=V_EPS)
    true_f = {"link_coulomb_pos": motor.friction.coulomb_pos,
              "motor_coulomb_pos": motor.motor_friction.coulomb_pos,
              "motor_viscous_neg": motor.motor_friction.viscous_neg}  # fmt: skip
    for i, j in enumerate(fit.joints):
        assert abs(j.values["stiffness"] - k[i]) < 0.02 * k[i], j.joint
        assert abs(j.values["rotor_inertia"] - jm[i]) < 0.02 * jm[i], j.joint
        for name, values in true_f.items():
            if name in j.why:  # the data's own verdict (printed): not a number to check
                print(j.joint, name, j.why[name])
                continue
            assert abs(j.values[name] - values[i]) < 0.05 * values[i], (j.joint, name)
    assert sum(len(j.why) for j in fit.joints) <= 2  # the slowest wrist's negative levels


def test_a_misspelt_element_is_refused_with_the_option_and_a_suggestion(rotflex, truth, rich):
    log = measured(run(rotflex, truth, rich, 2.0), seed=1)
    with pytest.raises(ParameterError, match=r"--model\); did you mean damping\?"):
        identify([log], rotflex, ("dampng",))


def _joint_fit(residual):
    from fjmanip.identify.regression import JointFit

    values = {"stiffness": 1.0, "link_coulomb_pos": 0.01, "link_coulomb_neg": 0.01}
    return JointFit("j1", dict(values), {k: 0.001 for k in values}, 1.0, 3, link_residual=residual)


def test_stick_slip_in_the_link_residual_marks_the_link_friction_not_identified():
    from fjmanip.identify.fit import residual_flags

    rng = np.random.default_rng(0)
    t = np.arange(20000) * 1e-3
    dq = np.where(np.sin(0.5 * t) > 0.3, 0.5, 0.0)[:, None]  # long dwells at rest
    r = rng.normal(0, 1e-3, t.size) + np.where(dq[:, 0] == 0, 0.01, 0.0) * np.sign(
        np.sin(0.25 * t)
    )  # a stuck joint holds a torque the model does not see
    fit = _joint_fit(r)
    flags = residual_flags([fit], [fit], dq, [t], 1e-3)
    assert "j1.stick_slip" in flags
    assert set(fit.unidentifiable) == {"link_coulomb_pos", "link_coulomb_neg"}
    clean = _joint_fit(rng.normal(0, 1e-3, t.size))
    assert residual_flags([clean], [clean], dq, [t], 1e-3) == {}


def test_a_coloured_link_residual_is_flagged():
    from fjmanip.identify.fit import residual_flags

    t = np.arange(20000) * 1e-3
    drift = _joint_fit(np.sin(2 * np.pi * t / 15.0))  # a slow unmodelled torque
    flags = residual_flags([drift], [drift], np.ones((t.size, 1)), [t], 1e-3)
    assert "j1.coloured" in flags
