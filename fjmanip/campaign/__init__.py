"""Stage 11, campaigns: parameter sweeps and Monte-Carlo studies of many runs.

A :class:`~fjmanip.campaign.space.ParameterSpace` (grids and seeded random samples) over a
picklable :class:`~fjmanip.campaign.scenario.Scenario` (:class:`PaperStudy` for the
paper's arm, :class:`ArmStudy` for any arm), run by :func:`campaign` locally or on a Dask
cluster, into a resumable run store (:mod:`~fjmanip.campaign.store`);
:mod:`~fjmanip.campaign.figures` draws stability maps and Monte-Carlo curves.
"""

from .arm_report import arm_table, run_arm_study
from .arm_study import ARM_PARAMETERS, ArmStudy
from .paper_study import PaperStudy
from .progress import Progress
from .runner import (
    EXECUTORS,
    CampaignResult,
    CampaignStatus,
    campaign,
    campaign_status,
    run_point,
)
from .scenario import CallableScenario, Parameter, Scenario
from .space import Distribution, LogUniform, Normal, ParameterSpace, Uniform
from .studies import STUDIES, montecarlo_table, run_study, stiffness_table

__all__ = [
    "ARM_PARAMETERS",
    "EXECUTORS",
    "STUDIES",
    "ArmStudy",
    "CallableScenario",
    "CampaignResult",
    "CampaignStatus",
    "Distribution",
    "LogUniform",
    "Normal",
    "PaperStudy",
    "Parameter",
    "ParameterSpace",
    "Progress",
    "Scenario",
    "Uniform",
    "arm_table",
    "campaign",
    "campaign_status",
    "montecarlo_table",
    "run_arm_study",
    "run_point",
    "run_study",
    "stiffness_table",
]
