"""Stage 9, analysis: what a run means — metrics, design checks, summaries.

:mod:`~fjmanip.analysis.metrics` (overshoots, path errors, peak torques, gain peaks),
:mod:`~fjmanip.analysis.stability` (the ASP and boundary-layer checks of Secs. IV–V) and
:mod:`~fjmanip.analysis.report`. The figures of a run are drawn by the result stage
(:mod:`fjmanip.result.figures`, ``SimulationResult.plot``).
"""

from .frozen_loop import FrozenLoopReport, frozen_gain_loop
from .linearization import linearize, plant_to_control
from .metrics import polyline_metrics
from .report import format_summary, run_summary
from .stability import (
    ASPReport,
    BoundaryLayerReport,
    PathReport,
    SingularityWarning,
    asp_along_path,
    asp_check,
    boundary_layer,
)

__all__ = [
    "ASPReport",
    "BoundaryLayerReport",
    "FrozenLoopReport",
    "PathReport",
    "SingularityWarning",
    "asp_along_path",
    "asp_check",
    "boundary_layer",
    "format_summary",
    "frozen_gain_loop",
    "linearize",
    "plant_to_control",
    "polyline_metrics",
    "run_summary",
]
