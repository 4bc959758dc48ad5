"""Observers: estimates from what the robot measures, beside any controller.

:class:`Observer` is the family interface (one update per control sample, from the
loop's :class:`~fjmanip.controllers.Measurement`, which it may hand on corrected);
:class:`Observed` runs observers in front of any controller and logs their estimates in
the run's controller log. Members: :class:`MomentumObserver` (De Luca et al. 2006), the
momentum-based residual that estimates the external joint torques (collisions, payloads),
and :class:`KalmanObserver`, a steady-state Kalman filter on the plant linearised at rest
that estimates the link state from what the ``sensors`` measure and hands it to the
controller; :class:`DifferencedRates` hands it the encoders' backward differences in place
of measured rates.
"""

from .base import Observed, Observer
from .differences import DifferencedRates
from .kalman import SENSORS, KalmanObserver
from .momentum import MomentumObserver

__all__ = [
    "SENSORS",
    "DifferencedRates",
    "KalmanObserver",
    "MomentumObserver",
    "Observed",
    "Observer",
]
