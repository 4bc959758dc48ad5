"""The laws any arm runs with: the paper's adaptive composites and the baselines' design rules.

The adaptive laws (``dsac``, ``dmsac``) have their gains designed and verified in closed
loop (:func:`fjmanip.design.design_gains`). Every other law is designed by its own rule
from the nominal model, on the arm DMSAC was designed for: the same plant, output, ideal
model (its bandwidth ω_n), start configuration and control period
(:func:`baseline_controller`). :func:`fjmanip.arm_run.prepare_arm`, ``fjmanip simulate
--controller``, the batteries and the arm studies all take a law from :data:`ARM_LAWS`.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import TYPE_CHECKING

from .errors import ParameterError

if TYPE_CHECKING:  # the controllers load when a baseline is designed: ARM_LAWS stays light
    import numpy as np
    from numpy.typing import NDArray

    from .controllers.base import Controller
    from .loop.ideal_model import IdealModel
    from .outputs.base import Output
    from .plant.base import FlexibleJointPlant
    from .result.result import SimulationResult

__all__ = ["ADAPTIVE_LAWS", "ARM_LAWS", "FIXED_BASE_LAWS", "baseline_controller", "check_law"]

#: The adaptive laws, designed by the any-arm rules (:func:`fjmanip.design.design_gains`).
ADAPTIVE_LAWS: tuple[str, ...] = ("dsac", "dmsac")

#: Every law an arm runs with: the adaptive ones, and the baselines by their rules on
#: DMSAC's nominal arm (:func:`baseline_controller`).
ARM_LAWS: tuple[str, ...] = (
    *ADAPTIVE_LAWS,
    "dmsac_manifold",
    "fixed_gain",
    "motor_pd",
    "model_based",
    "feedback_linearization",
    "dynamic_feedback_linearization",
    "torque_pbc",
    "torque_impedance",
)

#: The laws whose model is the fixed-base arm's (refused on a free-floating base).
FIXED_BASE_LAWS: tuple[str, ...] = (
    "dmsac_manifold",
    "motor_pd",
    "model_based",
    "feedback_linearization",
    "dynamic_feedback_linearization",
    "torque_pbc",
    "torque_impedance",
)


def check_law(law: str, *, free_base: bool = False, option: str = "controller") -> None:
    """Refuse a law that is not in :data:`ARM_LAWS`, or one the base cannot carry.

    Parameters
    ----------
    law : str
        The law's name.
    free_base : bool, optional
        Whether the arm is on a free-floating base.
    option : str, optional
        The option (CLI ``--controller``) the law came from, for the message.

    Raises
    ------
    ParameterError
        Naming the option, the law and what it may be.
    """
    if law not in ARM_LAWS:
        raise ParameterError(option, law, f"one of {', '.join(ARM_LAWS)}")
    if free_base and law in FIXED_BASE_LAWS:
        free = [name for name in ARM_LAWS if name not in FIXED_BASE_LAWS]
        raise ParameterError(
            option, law, f"{', '.join(free)} on a free-floating base ({law}'s model is the "
            "fixed-base arm's)",
        )  # fmt: skip


def baseline_controller(
    law: str,
    plant: FlexibleJointPlant,
    output: Output,
    ideal_model: IdealModel,
    q0: NDArray[np.float64],
    dt: float,
    composite: Controller,
    kv: NDArray[np.float64],
    nominal: Callable[[], SimulationResult],
) -> Controller:
    """One baseline, designed by its rule on DMSAC's nominal arm.

    * ``dmsac_manifold``: a copy of the designed DMSAC with the integral-manifold
      correction (:class:`~fjmanip.controllers.CorrectedComposite`);
    * ``fixed_gain``: DMSAC's gains frozen at the end of a nominal run, on its decoupled
      coordinates (:meth:`~fjmanip.controllers.FixedGainComposite.frozen_from`),
      gravity-compensated under gravity;
    * ``motor_pd``: the motor PD with gravity at the ideal model's bandwidth ω_n from q0
      (:meth:`~fjmanip.controllers.MotorPDGravity.design`);
    * ``model_based``: the model-based composite with DMSAC's K_v and its error poles at
      ω_n (:meth:`~fjmanip.controllers.ModelBasedComposite.design`);
    * ``feedback_linearization``: four error poles at ω_n, on the output (joint or task space)
      (:meth:`~fjmanip.controllers.FeedbackLinearization.design`);
    * ``dynamic_feedback_linearization``: De Luca's dynamic feedback on the coupled model,
      2d + 4 error poles at ω_n, on the output (Spong's static law where the plant has no
      coupling, d = 0) (:meth:`~fjmanip.controllers.DynamicFeedbackLinearization.design`);
    * ``torque_pbc``: joint-torque feedback (B_θ = B/2 where the sampling allows it) and
      the motor PD at ω_n (:meth:`~fjmanip.controllers.TorqueFeedbackPBC.design`);
    * ``torque_impedance``: the same, the PD mapped to a Cartesian impedance on the output
      at q0 (:meth:`~fjmanip.controllers.TorqueFeedbackImpedance.design`).

    Parameters
    ----------
    law : str
        One of :data:`ARM_LAWS` other than the adaptive ones.
    plant : FlexibleJointPlant
        The nominal plant.
    output : Output
        The square output.
    ideal_model : IdealModel
        Eq. (7); its bandwidth ω_n, rad/s, places the baselines' poles.
    q0 : numpy.ndarray
        Start configuration, rad (or m), shape (n,).
    dt : float
        Control period, s.
    composite : Controller
        The designed DMSAC (gravity-compensated under gravity).
    kv : numpy.ndarray
        Its designed K_v, shape (n,) or (n, n).
    nominal : callable
        Runs the designed DMSAC on the nominal plant and returns its result (called
        for ``fixed_gain`` only).

    Raises
    ------
    ParameterError
        For an adaptive or unknown law.
    """
    import numpy as np

    from .controllers.baselines import (
        FixedGainComposite,
        GravityCompensation,
        ModelBasedComposite,
        MotorPDGravity,
    )
    from .controllers.dynamic_feedback import DynamicFeedbackLinearization
    from .controllers.feedback_linearization import FeedbackLinearization
    from .controllers.manifold_correction import CorrectedComposite
    from .controllers.torque_feedback import TorqueFeedbackImpedance, TorqueFeedbackPBC

    check_law(law)
    if law in ADAPTIVE_LAWS:
        raise ParameterError("law", law, "a baseline (the adaptive laws are designed)")
    bandwidth = ideal_model.bandwidth
    if law == "dmsac_manifold":
        return CorrectedComposite(copy.deepcopy(composite), plant, output, ideal_model)
    if law == "fixed_gain":
        frozen: Controller = FixedGainComposite.frozen_from(nominal(), sample_time=dt)
        if bool(np.any(np.asarray(plant.link.gravity) != 0)):
            frozen = GravityCompensation(frozen, plant)
        return frozen
    if law == "motor_pd":
        return MotorPDGravity.design(plant, output, q0, bandwidth, sample_time=dt)
    if law == "model_based":
        return ModelBasedComposite.design(plant, output, ideal_model, kv, sample_time=dt)
    if law == "feedback_linearization":
        return FeedbackLinearization.design(plant, output, ideal_model, sample_time=dt)
    if law == "dynamic_feedback_linearization":
        return DynamicFeedbackLinearization.design(plant, output, ideal_model, sample_time=dt)
    if law == "torque_pbc":
        return TorqueFeedbackPBC.design(plant, output, q0, bandwidth, sample_time=dt)
    return TorqueFeedbackImpedance.design(plant, output, q0, bandwidth, sample_time=dt)
