"""Stage 11, campaigns: parameter sweeps and Monte-Carlo studies of many runs.

A :class:`~fjmanip.campaign.space.ParameterSpace` (grids and seeded random samples) over a
picklable :class:`~fjmanip.campaign.scenario.Scenario` (:class:`PaperStudy` for the
paper's arm), run by :func:`campaign` locally or on a Dask cluster, into a resumable tidy
table; :mod:`~fjmanip.campaign.figures` draws stability maps and Monte-Carlo curves.
"""

from .paper_study import PaperStudy
from .progress import Progress
from .runner import EXECUTORS, CampaignResult, campaign, run_point
from .scenario import CallableScenario, Parameter, Scenario
from .space import Distribution, LogUniform, Normal, ParameterSpace, Uniform
from .studies import STUDIES, montecarlo_table, run_study, stiffness_table

__all__ = [
    "EXECUTORS",
    "STUDIES",
    "CallableScenario",
    "CampaignResult",
    "Distribution",
    "LogUniform",
    "Normal",
    "PaperStudy",
    "Parameter",
    "ParameterSpace",
    "Progress",
    "Scenario",
    "Uniform",
    "campaign",
    "montecarlo_table",
    "run_point",
    "run_study",
    "stiffness_table",
]
