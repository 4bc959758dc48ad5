"""Stage 4b, identification: fit a drive to logs, design the excitation, validate, write a card.

A lab's logs (:mod:`~fjmanip.identify.log`: link and motor encoders, motor torque, a torque
sensor) are filtered and differentiated (:mod:`~fjmanip.identify.signals`), the drive's
parameters fitted joint by joint with the link dynamics from the arm's URDF
(:mod:`~fjmanip.identify.fit`), the result checked on a held-out log and written as an
actuator card (:mod:`~fjmanip.identify.validate`); :mod:`~fjmanip.identify.excitation`
designs the motion that makes them identifiable. It builds on the loop, plant and motor
stages.
"""

from .excitation import FourierExcitation, design_excitation, write_excitation
from .fit import ELEMENTS, Identification, JointFit, identify
from .log import DriveLog, log_from_result, read_drive_log, read_drive_logs, write_drive_log
from .validate import card_text, validate, write_card

__all__ = [
    "ELEMENTS",
    "DriveLog",
    "FourierExcitation",
    "Identification",
    "JointFit",
    "card_text",
    "design_excitation",
    "identify",
    "log_from_result",
    "read_drive_log",
    "read_drive_logs",
    "validate",
    "write_card",
    "write_drive_log",
    "write_excitation",
]
