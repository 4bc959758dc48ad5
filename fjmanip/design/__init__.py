"""Stage: designs for any arm: a demo path that fits it, and DSAC/DMSAC gains for it.

:func:`demo_trajectory` and :func:`start_configuration` give a smooth path within the
arm's limits and workspace; :func:`predict_gains` sizes the composite laws' gains from the
nominal model and :func:`design_gains` verifies them in closed loop.
"""

from .demo import (
    DEMO_PERIOD,
    DEMO_PERIODS,
    demo_trajectory,
    fitted_demo,
    joint_limits,
    start_configuration,
)
from .gains import (
    DesignRules,
    GainDesign,
    Law,
    coupled_errors,
    predict_gains,
    predicted_errors,
    slow_loop,
)
from .refine import DEFAULT_TRANSIENT, controller_for, design_gains, tracking_errors

__all__ = [
    "DEFAULT_TRANSIENT",
    "DEMO_PERIOD",
    "DEMO_PERIODS",
    "DesignRules",
    "GainDesign",
    "Law",
    "controller_for",
    "coupled_errors",
    "demo_trajectory",
    "design_gains",
    "fitted_demo",
    "joint_limits",
    "predict_gains",
    "predicted_errors",
    "slow_loop",
    "start_configuration",
    "tracking_errors",
]
