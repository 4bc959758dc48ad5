"""fjmanip: simulation and adaptive output-feedback control of flexible-joint arms.

The package is laid out by stage, each importing only from the stages before it:
robot → motor → plant → steppers → outputs → controllers → result → loop → analysis →
paper and design → campaign, with :mod:`fjmanip.api` (:func:`simulate`),
:mod:`fjmanip.arm_run` (any arm out of the box) and :mod:`fjmanip.cli` on top.

Link dynamics from Pinocchio on any URDF, a separate motor layer (rotors, joint
springs, friction, rotor–link coupling), the composite DSAC and DMSAC controllers of
Ulrich & Sasiadek's flexible-joint space manipulator paper, and its square-trajectory
benchmark. Typical use::

    import fjmanip
    result = fjmanip.simulate("paper_two_link", fjmanip.paper_controller("dsac"))

The names below are loaded on first use (PEP 562), so ``import fjmanip`` — and every
``fjmanip`` command — starts without importing what a run does not need.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the eager imports, for type checkers and editors
    from .analysis import asp_along_path, asp_check, boundary_layer, polyline_metrics
    from .api import simulate, simulate_many
    from .controllers import (
        DMSAC,
        DSAC,
        CallableController,
        Controller,
        CorrectedComposite,
        DMSACGains,
        DSACGains,
        DynamicFeedbackLinearization,
        FeedbackLinearization,
        FixedGainComposite,
        LoopDimensions,
        Measurement,
        ModelBasedComposite,
        MotorPDGravity,
        TorqueFeedbackImpedance,
        TorqueFeedbackPBC,
    )
    from .errors import (
        DimensionError,
        FjmanipError,
        FrameNotFoundError,
        JointNotFoundError,
        NonFiniteInputError,
        OptionalDependencyError,
        ParameterError,
        PathError,
        ResultFileError,
        RobotLoadError,
        SimulationDiverged,
        UnknownNameError,
        UnsupportedJointError,
        WorkspaceError,
    )
    from .loop import (
        CallableTrajectory,
        ClosedLoop,
        ComputationDelay,
        EncoderQuantization,
        IdealModel,
        MeasurementNoise,
        PayloadCapture,
        PolylineTrajectory,
        SquareTrajectory,
        StiffnessChange,
        TorqueSaturation,
        Trajectory,
        build_loop,
    )
    from .loop.ideal_model import DiscreteIdealModel
    from .motor import (
        CubicSoftWindupStiffness,
        FrictionModel,
        LinearStiffness,
        MotorLayer,
        NoFriction,
        StiffnessModel,
        TanhFriction,
        ViscousFriction,
        load_motor_layer,
        motor_layer_from_dict,
    )
    from .observers import (
        KalmanObserver,
        MomentumObserver,
        NicosiaTomeiObserver,
        Observed,
        Sensors,
    )
    from .outputs import JointSpaceOutput, Output, TaskSpaceOutput, inverse_kinematics
    from .paper import (
        PAPER,
        paper_controller,
        paper_ideal_model,
        paper_initial_configuration,
        paper_plant,
        paper_robot,
        paper_trajectory,
    )
    from .plant import (
        FlexibleJointPlant,
        FreeFloatingPlant,
        RigidPlant,
        Spacecraft,
        flexible_arm,
        rigid_limit,
    )
    from .result import SimulationResult
    from .robot import LinkModel, load_robot, planar_chain_urdf, write_planar_chain
    from .steppers import native_available

__version__ = "0.4.0"

__all__ = [
    "DMSAC",
    "DSAC",
    "PAPER",
    "CallableController",
    "CallableTrajectory",
    "ClosedLoop",
    "ComputationDelay",
    "Controller",
    "CorrectedComposite",
    "CubicSoftWindupStiffness",
    "DMSACGains",
    "DSACGains",
    "DimensionError",
    "DiscreteIdealModel",
    "DynamicFeedbackLinearization",
    "EncoderQuantization",
    "FeedbackLinearization",
    "FixedGainComposite",
    "FjmanipError",
    "FlexibleJointPlant",
    "FrameNotFoundError",
    "FreeFloatingPlant",
    "FrictionModel",
    "IdealModel",
    "JointNotFoundError",
    "JointSpaceOutput",
    "KalmanObserver",
    "LinearStiffness",
    "LinkModel",
    "LoopDimensions",
    "Measurement",
    "MeasurementNoise",
    "ModelBasedComposite",
    "MomentumObserver",
    "MotorLayer",
    "MotorPDGravity",
    "NicosiaTomeiObserver",
    "NoFriction",
    "NonFiniteInputError",
    "Observed",
    "OptionalDependencyError",
    "Output",
    "ParameterError",
    "PathError",
    "PayloadCapture",
    "PolylineTrajectory",
    "ResultFileError",
    "RigidPlant",
    "RobotLoadError",
    "Sensors",
    "SimulationDiverged",
    "SimulationResult",
    "Spacecraft",
    "SquareTrajectory",
    "StiffnessChange",
    "StiffnessModel",
    "TanhFriction",
    "TaskSpaceOutput",
    "TorqueFeedbackImpedance",
    "TorqueFeedbackPBC",
    "TorqueSaturation",
    "Trajectory",
    "UnknownNameError",
    "UnsupportedJointError",
    "ViscousFriction",
    "WorkspaceError",
    "__version__",
    "asp_along_path",
    "asp_check",
    "boundary_layer",
    "build_loop",
    "flexible_arm",
    "inverse_kinematics",
    "load_motor_layer",
    "load_robot",
    "motor_layer_from_dict",
    "native_available",
    "paper_controller",
    "paper_ideal_model",
    "paper_initial_configuration",
    "paper_plant",
    "paper_robot",
    "paper_trajectory",
    "planar_chain_urdf",
    "polyline_metrics",
    "rigid_limit",
    "simulate",
    "simulate_many",
    "write_planar_chain",
]

#: Where each public name lives (relative to this package).
_LAZY: dict[str, str] = {
    "DMSAC": ".controllers",
    "DSAC": ".controllers",
    "PAPER": ".paper",
    "CallableController": ".controllers",
    "CallableTrajectory": ".loop",
    "ClosedLoop": ".loop",
    "ComputationDelay": ".loop",
    "Controller": ".controllers",
    "CorrectedComposite": ".controllers",
    "CubicSoftWindupStiffness": ".motor",
    "DMSACGains": ".controllers",
    "DSACGains": ".controllers",
    "DimensionError": ".errors",
    "DiscreteIdealModel": ".loop.ideal_model",
    "DynamicFeedbackLinearization": ".controllers",
    "EncoderQuantization": ".loop",
    "FeedbackLinearization": ".controllers",
    "FixedGainComposite": ".controllers",
    "FjmanipError": ".errors",
    "FlexibleJointPlant": ".plant",
    "FrameNotFoundError": ".errors",
    "FreeFloatingPlant": ".plant",
    "FrictionModel": ".motor",
    "IdealModel": ".loop",
    "JointNotFoundError": ".errors",
    "JointSpaceOutput": ".outputs",
    "LinearStiffness": ".motor",
    "LinkModel": ".robot",
    "LoopDimensions": ".controllers",
    "Measurement": ".controllers",
    "MeasurementNoise": ".loop",
    "ModelBasedComposite": ".controllers",
    "MomentumObserver": ".observers",
    "KalmanObserver": ".observers",
    "NicosiaTomeiObserver": ".observers",
    "Sensors": ".observers",
    "Observed": ".observers",
    "MotorLayer": ".motor",
    "MotorPDGravity": ".controllers",
    "TorqueFeedbackImpedance": ".controllers",
    "TorqueFeedbackPBC": ".controllers",
    "NoFriction": ".motor",
    "NonFiniteInputError": ".errors",
    "OptionalDependencyError": ".errors",
    "Output": ".outputs",
    "ParameterError": ".errors",
    "PathError": ".errors",
    "PayloadCapture": ".loop",
    "PolylineTrajectory": ".loop",
    "ResultFileError": ".errors",
    "RigidPlant": ".plant",
    "RobotLoadError": ".errors",
    "SimulationDiverged": ".errors",
    "SimulationResult": ".result",
    "Spacecraft": ".plant",
    "SquareTrajectory": ".loop",
    "StiffnessChange": ".loop",
    "StiffnessModel": ".motor",
    "TanhFriction": ".motor",
    "TaskSpaceOutput": ".outputs",
    "TorqueSaturation": ".loop",
    "Trajectory": ".loop",
    "UnknownNameError": ".errors",
    "UnsupportedJointError": ".errors",
    "ViscousFriction": ".motor",
    "WorkspaceError": ".errors",
    "asp_along_path": ".analysis",
    "asp_check": ".analysis",
    "boundary_layer": ".analysis",
    "build_loop": ".loop",
    "flexible_arm": ".plant",
    "inverse_kinematics": ".outputs",
    "load_motor_layer": ".motor",
    "load_robot": ".robot",
    "motor_layer_from_dict": ".motor",
    "native_available": ".steppers",
    "paper_controller": ".paper",
    "paper_ideal_model": ".paper",
    "paper_initial_configuration": ".paper",
    "paper_plant": ".paper",
    "paper_robot": ".paper",
    "paper_trajectory": ".paper",
    "planar_chain_urdf": ".robot",
    "polyline_metrics": ".analysis",
    "rigid_limit": ".plant",
    "simulate": ".api",
    "simulate_many": ".api",
    "write_planar_chain": ".robot",
}


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use; subpackages import as usual."""
    module = _LAZY.get(name)
    if module is not None:
        value = getattr(importlib.import_module(module, __name__), name)
        globals()[name] = value  # once
        return value
    try:
        return importlib.import_module(f".{name}", __name__)
    except ModuleNotFoundError as exc:
        if exc.name != f"{__name__}.{name}":
            raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
