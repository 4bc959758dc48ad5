"""Stage 7, the result: the container a run fills, with named signals and metadata.

:class:`SimulationResult` is written by the loop's engines and read by the analysis
stage; it saves and loads itself atomically.
"""

from .result import SIGNALS, SimulationResult

__all__ = ["SIGNALS", "SimulationResult"]
