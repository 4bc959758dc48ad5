"""Presets: an arm's complete default run, named and explicit, and each arm's default plant.

A :class:`Preset` is everything :func:`fjmanip.simulate` fills in for an arm when the
caller gives only a robot and a controller: the plant, the output, the ideal model, the
commanded path and the duration. :data:`PRESETS` holds the built-in ones, by the robot
name they apply to — today the paper's arm alone (``"paper_two_link"``: its nominal plant,
the output (x, y) with α = 0.5, the ideal model (7) with ω_n = 10 rad/s and ζ = 0.9, the
square and 60 s of Sec. VI). ``simulate(..., preset="auto")`` (the default) takes the
arm's preset when there is one, ``preset=None`` none, and a :class:`Preset` of one's own
applies it to any arm; nothing else in fjmanip applies the paper's numbers.

:func:`default_plant` is the plant an arm gets without one: its preset's, a bundled
motor layer where one exists, else the representative one.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from .errors import ParameterError
from .loop.ideal_model import IdealModel
from .loop.trajectories import Trajectory
from .outputs.base import Output
from .paper.preset import (
    PAPER,
    paper_ideal_model,
    paper_output,
    paper_trajectory,
    plant_from_name,
)
from .plant.arms import arm_names, flexible_arm
from .plant.base import FlexibleJointPlant
from .plant.representative import representative_motor_layer
from .robot.link_model import LinkModel

__all__ = ["PAPER_PRESET", "PRESETS", "Preset", "default_plant", "preset_for"]


@dataclass(frozen=True)
class Preset:
    """An arm's default run: what :func:`fjmanip.simulate` fills in when left out.

    Attributes
    ----------
    name : str
        What it is (goes into ``metadata["defaults"]``).
    plant : callable
        ``plant(link) -> FlexibleJointPlant``: the plant on the loaded arm.
    output : callable
        ``output() -> Output``.
    ideal_model : callable
        ``ideal_model(m) -> IdealModel`` for an output of m components.
    trajectory : callable
        ``trajectory() -> Trajectory``: the commanded output positions.
    duration : float
        Simulated time, s.
    plant_source : str
        What the plant is (goes into ``metadata["defaults"]["plant"]``).
    """

    name: str
    plant: Callable[[LinkModel], FlexibleJointPlant]
    output: Callable[[], Output]
    ideal_model: Callable[[int], IdealModel]
    trajectory: Callable[[], Trajectory]
    duration: float
    plant_source: str = "the preset's plant"

    def __post_init__(self) -> None:
        if not (self.duration > 0):
            raise ParameterError("preset duration", self.duration, "> 0 (s)")


#: The paper's case (Sec. VI): its nominal plant, output, ideal model, square and 60 s.
PAPER_PRESET = Preset(
    name="the paper's case (fjmanip.paper)",
    plant=lambda link: plant_from_name("nominal", link),
    output=paper_output,
    ideal_model=paper_ideal_model,
    trajectory=paper_trajectory,
    duration=PAPER.duration,
    plant_source="the paper's nominal plant (fjmanip.paper)",
)

#: The built-in presets, by the robot name they apply to (read-only).
PRESETS: Mapping[str, Preset] = MappingProxyType({PAPER.robot: PAPER_PRESET})


def preset_for(link: LinkModel, preset: Preset | str | None = "auto") -> Preset | None:
    """The preset a run of ``link`` uses.

    Parameters
    ----------
    link : LinkModel
        The arm.
    preset : Preset, str or None, optional
        ``"auto"``: the arm's entry in :data:`PRESETS` (by its name), if any; a name of
        :data:`PRESETS`; a :class:`Preset`; or ``None`` (no preset).
    """
    if preset is None or isinstance(preset, Preset):
        return preset
    if preset == "auto":
        return PRESETS.get(link.name)
    if isinstance(preset, str) and preset in PRESETS:
        return PRESETS[preset]
    raise ParameterError("preset", preset, f"'auto', None, a Preset or one of {sorted(PRESETS)}")


def default_plant(link: LinkModel) -> tuple[FlexibleJointPlant, str]:
    """The plant a run uses when none is given, and where it came from.

    Parameters
    ----------
    link : LinkModel
        The arm.

    Returns
    -------
    plant : FlexibleJointPlant
        The arm's preset's plant (the paper's nominal plant on its arm), a bundled motor
        layer where one exists, else :func:`~fjmanip.plant.representative_motor_layer`'s.
    source : str
        Where it came from (goes into ``metadata["defaults"]``).
    """
    preset = PRESETS.get(link.name)
    if preset is not None:
        return preset.plant(link), preset.plant_source
    if link.name in arm_names():
        source = f"bundled motor layer urdf/{link.name}.motor.toml"
        return flexible_arm(link.name, link=link), source
    plant = FlexibleJointPlant(link, representative_motor_layer(link))
    return plant, (
        "representative motor layer (fjmanip.plant.representative_motor_layer: J_m = 0.5 M_ii, "
        "springs for a 60 rad/s locked-rotor frequency, geared rotors without rotor-link "
        "coupling; the numbers are in metadata['plant']['motor_source']); give plant=... "
        "with the arm's own data"
    )
