"""Friction from joint-torque-sensor logs: the identification torque-controlled arms need most.

A torque-controlled arm (Franka, KUKA LBR, a cobot with joint-torque sensors) logs link
angles, rates and the sensed joint torque, with jittered stamps and dropped samples, and
no motor angle. :mod:`~fjmanip.identify.friction.log` reads such logs,
:mod:`~fjmanip.identify.friction.prepare` turns them into each joint's friction torque
(subtracting the arm's rigid-body model from a raw reading),
:mod:`~fjmanip.identify.friction.models` holds the models (Coulomb–viscous, Stribeck,
LuGre, Dahl), :mod:`~fjmanip.identify.friction.fit` fits them with honest error bars and
flags, and :mod:`~fjmanip.identify.friction.command` writes the report, the card and the
figure (``fjmanip identify --friction``).
"""

from .command import default_cutoff, run_identify_friction
from .fit import Extras, ModelFit, fit_segments
from .log import FrictionLog, read_friction_log
from .models import FRICTION_FIT_MODELS, FrictionFitModel, fit_model
from .prepare import prepare

__all__ = [
    "FRICTION_FIT_MODELS",
    "Extras",
    "FrictionFitModel",
    "FrictionLog",
    "ModelFit",
    "default_cutoff",
    "fit_model",
    "fit_segments",
    "prepare",
    "read_friction_log",
    "run_identify_friction",
]
