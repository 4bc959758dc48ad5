"""Stage 10, the paper: every number of Ulrich & Sasiadek's benchmark and its six cases.

:mod:`~fjmanip.paper.preset` holds the arm, plants, gains, ideal model, output and
square trajectory of Sec. VI, the Appendix and BENCHMARK.md; :mod:`~fjmanip.paper.benchmark`
runs the six cases end to end and compares them with the paper's reported figures.
"""

from .benchmark import (
    ALL_CASES,
    CaseOutcome,
    format_table,
    parse_cases,
    run_case,
    run_paper,
    summary_to_pandas,
)
from .compare import CONTROLLERS, SCENARIOS, Scenario, compare_table, run_compare
from .preset import (
    GAIN_VARIANTS,
    LEAKY_SIGMA_E,
    PAPER,
    PAPER_CASES,
    PAPER_REPORTED,
    PaperParameters,
    PlantCase,
    leaky_gains,
    paper_controller,
    paper_dmsac_gains,
    paper_dsac_gains,
    paper_ideal_model,
    paper_initial_configuration,
    paper_motor_layer,
    paper_output,
    paper_plant,
    paper_robot,
    paper_trajectory,
    plant_from_name,
)

__all__ = [
    "ALL_CASES",
    "CONTROLLERS",
    "GAIN_VARIANTS",
    "LEAKY_SIGMA_E",
    "PAPER",
    "PAPER_CASES",
    "PAPER_REPORTED",
    "SCENARIOS",
    "CaseOutcome",
    "PaperParameters",
    "PlantCase",
    "Scenario",
    "compare_table",
    "format_table",
    "leaky_gains",
    "paper_controller",
    "paper_dmsac_gains",
    "paper_dsac_gains",
    "paper_ideal_model",
    "paper_initial_configuration",
    "paper_motor_layer",
    "paper_output",
    "paper_plant",
    "paper_robot",
    "paper_trajectory",
    "parse_cases",
    "plant_from_name",
    "run_case",
    "run_compare",
    "run_paper",
    "summary_to_pandas",
]
