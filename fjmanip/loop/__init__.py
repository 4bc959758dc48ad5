"""Stage 8, the loop: reference, closed loop, recorder, divergence check and engines.

The ideal model (7) and the trajectories make the reference; :func:`build_loop` resolves
and checks every piece of a run into a :class:`ClosedLoop` value, which an engine of
:data:`ENGINES` runs (:func:`run_loop`) into a
:class:`~fjmanip.result.SimulationResult`.
"""

from .closed_loop import SENSORS, ClosedLoop, build_loop
from .compiled import CompiledEngine
from .divergence import Divergence, DivergenceCheck
from .engine import ENGINES, Engine, PythonEngine, run_loop
from .events import (
    ComputationDelay,
    EncoderQuantization,
    Event,
    EventRunner,
    MeasurementNoise,
    PayloadCapture,
    StiffnessChange,
    TorqueSaturation,
)
from .ideal_model import DiscreteIdealModel, IdealModel
from .many import run_loops
from .recorder import Recorder
from .singularity import warn_on_singularities
from .trajectories import (
    CallableTrajectory,
    HarmonicTrajectory,
    PolylineTrajectory,
    SquareTrajectory,
    Trajectory,
)
from .workspace import check_workspace

__all__ = [
    "ENGINES",
    "SENSORS",
    "CallableTrajectory",
    "ClosedLoop",
    "CompiledEngine",
    "ComputationDelay",
    "DiscreteIdealModel",
    "Divergence",
    "DivergenceCheck",
    "EncoderQuantization",
    "Engine",
    "Event",
    "EventRunner",
    "HarmonicTrajectory",
    "IdealModel",
    "MeasurementNoise",
    "PayloadCapture",
    "PolylineTrajectory",
    "PythonEngine",
    "Recorder",
    "SquareTrajectory",
    "StiffnessChange",
    "TorqueSaturation",
    "Trajectory",
    "build_loop",
    "check_workspace",
    "run_loop",
    "run_loops",
    "warn_on_singularities",
]
