"""Stage 7, the result: the container a run fills, with named signals and metadata.

:class:`SimulationResult` is written by the loop's engines and read by the analysis
stage; it saves and loads itself atomically. :mod:`~fjmanip.result.base_motion` reads a
free-floating base's attitude and drift from it.
"""

from .base_motion import base_attitude, base_displacement, base_motion, base_summary
from .result import SIGNALS, SimulationResult

__all__ = [
    "SIGNALS",
    "SimulationResult",
    "base_attitude",
    "base_displacement",
    "base_motion",
    "base_summary",
]
