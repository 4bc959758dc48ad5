"""Stage 6, the controllers: the family interface, the composite adaptive laws, their gains.

:class:`Controller` (what a controller receives and returns), DSAC (23) and DMSAC (24)
with the decentralised adaptation (36)–(40), (52), the baselines, exact feedback
linearisation (:mod:`~fjmanip.controllers.feedback_linearization`; by dynamic feedback on
the coupled model, :mod:`~fjmanip.controllers.dynamic_feedback`), joint-torque feedback
with passivity-based control (:mod:`~fjmanip.controllers.torque_feedback`), the
composite with its integral-manifold correction
(:mod:`~fjmanip.controllers.manifold_correction`), and
:mod:`~fjmanip.controllers.tuning` (inertia-scaled gain sets for any arm).
"""

from .adaptation import DecentralisedGain, axis_mask, proportional_gain
from .base import CallableController, Controller, LoopDimensions, Measurement
from .baselines import (
    FixedGainComposite,
    GravityCompensation,
    ModelBasedComposite,
    MotorPDGravity,
)
from .composite import DMSAC, DSAC, CompositeAdaptiveController
from .dynamic_feedback import DynamicFeedbackLinearization
from .feedback_linearization import FeedbackLinearization
from .gains import DMSACGains, DSACGains
from .manifold_correction import CorrectedComposite
from .torque_feedback import TorqueFeedbackImpedance, TorqueFeedbackPBC
from .tuning import effective_inertia, fast_damping, scaled_dmsac_gains, scaled_dsac_gains

__all__ = [
    "DMSAC",
    "DSAC",
    "CallableController",
    "CompositeAdaptiveController",
    "Controller",
    "CorrectedComposite",
    "DMSACGains",
    "DSACGains",
    "DecentralisedGain",
    "DynamicFeedbackLinearization",
    "FeedbackLinearization",
    "FixedGainComposite",
    "GravityCompensation",
    "LoopDimensions",
    "Measurement",
    "ModelBasedComposite",
    "MotorPDGravity",
    "TorqueFeedbackImpedance",
    "TorqueFeedbackPBC",
    "axis_mask",
    "effective_inertia",
    "fast_damping",
    "proportional_gain",
    "scaled_dmsac_gains",
    "scaled_dsac_gains",
]
