"""The laws any arm runs with: names checked at the boundary, each baseline by its rule."""

import numpy as np
import pytest

from fjmanip.arm_laws import (
    ADAPTIVE_LAWS,
    ARM_LAWS,
    FIXED_BASE_LAWS,
    baseline_controller,
    check_law,
)
from fjmanip.controllers import (
    CorrectedComposite,
    DynamicFeedbackLinearization,
    FeedbackLinearization,
    FixedGainComposite,
    ModelBasedComposite,
    MotorPDGravity,
    TorqueFeedbackImpedance,
    TorqueFeedbackPBC,
)
from fjmanip.errors import ParameterError


@pytest.fixture(scope="module")
def planar_run():
    from fjmanip.arm_run import prepare_arm

    return prepare_arm("planar_three_link", law="dmsac", duration=2.0)


def test_a_bad_name_or_a_fixed_base_law_on_a_free_base_is_refused_with_the_choices():
    with pytest.raises(ParameterError, match=r"'controller'.*torque_impedance") as bad:
        check_law("torque-pbc")
    assert isinstance(bad.value, ValueError) and bad.value.value == "torque-pbc"
    for law in ARM_LAWS:
        check_law(law)
        if law in FIXED_BASE_LAWS:
            with pytest.raises(ParameterError, match="free-floating base"):
                check_law(law, free_base=True)
        else:
            check_law(law, free_base=True)
    assert set(ADAPTIVE_LAWS) < set(ARM_LAWS) and not set(ADAPTIVE_LAWS) & set(FIXED_BASE_LAWS)


def test_each_baseline_is_the_controller_its_rule_names(planar_run):
    run = planar_run
    kinds = {"dmsac_manifold": CorrectedComposite, "fixed_gain": FixedGainComposite,
             "motor_pd": MotorPDGravity, "model_based": ModelBasedComposite,
             "feedback_linearization": FeedbackLinearization, "torque_pbc": TorqueFeedbackPBC,
             "dynamic_feedback_linearization": DynamicFeedbackLinearization,
             "torque_impedance": TorqueFeedbackImpedance}  # fmt: skip
    assert set(kinds) == set(ARM_LAWS) - set(ADAPTIVE_LAWS)
    from fjmanip.arm_run import run_arm_loop

    calls = []

    def nominal():
        calls.append(1)
        return run_arm_loop(run)

    for law, kind in kinds.items():
        ctrl = baseline_controller(law, run.plant, run.output, run.ideal_model, run.q0, run.dt,
                                   run.controller, run.design.gains.kv, nominal)  # fmt: skip
        assert type(ctrl) is kind, law
    assert calls == [1]  # the nominal run is asked for by fixed_gain alone
    corrected = baseline_controller("dmsac_manifold", run.plant, run.output, run.ideal_model,
                                    run.q0, run.dt, run.controller, run.design.gains.kv,
                                    nominal)  # fmt: skip
    assert corrected.law is not run.controller  # a copy: the designed DMSAC is left alone
    pd = baseline_controller("motor_pd", run.plant, run.output, run.ideal_model, run.q0,
                             run.dt, run.controller, run.design.gains.kv, nominal)  # fmt: skip
    assert np.all(np.asarray(pd.kp) > 0)
    for law in ADAPTIVE_LAWS:
        with pytest.raises(ParameterError, match="baseline"):
            baseline_controller(law, run.plant, run.output, run.ideal_model, run.q0, run.dt,
                                run.controller, run.design.gains.kv, nominal)  # fmt: skip
