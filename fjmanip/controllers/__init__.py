"""Controllers: the family interface, the composite adaptive laws and their gains."""

from .adaptation import DecentralisedGain, axis_mask, proportional_gain
from .base import CallableController, Controller, LoopDimensions, Measurement
from .composite import DMSAC, DSAC, CompositeAdaptiveController
from .gains import DMSACGains, DSACGains

__all__ = [
    "DMSAC",
    "DSAC",
    "CallableController",
    "CompositeAdaptiveController",
    "Controller",
    "DMSACGains",
    "DSACGains",
    "DecentralisedGain",
    "LoopDimensions",
    "Measurement",
    "axis_mask",
    "proportional_gain",
]
