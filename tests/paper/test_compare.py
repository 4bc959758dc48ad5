"""The robustness comparison: every controller designed on the nominal plant, by name."""

import fjmanip
from fjmanip.outputs import TaskSpaceOutput
from fjmanip.paper.compare import CONTROLLERS, design_controllers


def test_every_controller_of_the_comparison_is_designed_on_the_papers_task_output():
    made = design_controllers(duration=2.0)
    assert set(made) == set(CONTROLLERS)
    fl = made["feedback_linearization"]()
    assert isinstance(fl, fjmanip.FeedbackLinearization)
    assert isinstance(fl.output, TaskSpaceOutput) and fl.output.components == ("x", "y")
    corrected = made["dmsac_manifold"]()
    assert isinstance(corrected, fjmanip.CorrectedComposite)
    assert isinstance(corrected.law, fjmanip.DMSAC)
    assert made["dmsac_manifold"]() is not corrected  # a fresh controller per call
    assert isinstance(made["torque_impedance"](), fjmanip.TorqueFeedbackImpedance)
