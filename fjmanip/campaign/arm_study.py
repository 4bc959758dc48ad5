"""Any arm's robustness study: gains designed once on the nominal plant, the true one varied.

:class:`ArmStudy` takes the arm options of ``fjmanip simulate`` (a robot name or URDF, the
joints kept, the output, gravity, a motor file or cards, a free-floating base). In the
parent, :meth:`ArmStudy.prepare` designs the gains of each law once
(:func:`fjmanip.arm_run.prepare_arm`: the any-arm rules and their verification runs on
the nominal plant), and each baseline by its own rule on the same nominal arm
(:data:`~fjmanip.arm_laws.ARM_LAWS`, :func:`fjmanip.arm_run.with_law`); each run then
perturbs the *true* plant (stiffness, rotor inertia, link masses, payload, drive damping,
backlash and friction, the spacecraft's mass), the sensors (noise) and the gains' scale,
and runs the designed law on it, from rest in the true plant's static equilibrium at the
start configuration (under gravity, the motors where the true springs hold the arm, not
where the nominal model says they would). The study pickles with its designs, so workers
never design anything again.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..arm_laws import ADAPTIVE_LAWS, ARM_LAWS, check_law
from ..arm_run import ArmRun, prepare_arm, with_law
from ..controllers.base import Controller
from ..design import controller_for
from ..errors import ParameterError
from ..loop.closed_loop import ClosedLoop, build_loop
from ..loop.events import Event, MeasurementNoise, PayloadCapture
from ..plant.base import FlexibleJointPlant
from ..plant.floating import FreeFloatingPlant
from ..plant.spacecraft import Spacecraft
from .perturb import perturbed_motor, scaled_gains, scaled_link, varies
from .scenario import Parameter, Scenario
from .space import ParameterSpace

__all__ = ["ADAPTIVE_LAWS", "ARM_LAWS", "ARM_PARAMETERS", "ArmStudy"]

#: What an arm study varies (``NAME[i]``: joint i alone, for the per-joint ones).
ARM_PARAMETERS: dict[str, Parameter] = {
    "controller": Parameter("the control law", "choice", ARM_LAWS),
    "stiffness_scale": Parameter("factor on every joint's spring, any model (per joint: [i])"),
    "rotor_inertia_scale": Parameter("factor on every rotor inertia J_m (per joint: [i])"),
    "link_mass_scale": Parameter("factor on every link's mass and rotational inertia"),
    "payload_mass": Parameter("point payload at the end effector from t = 0, kg", "nonnegative"),
    "damping": Parameter("transmission damping, N·m·s/rad (per joint: [i])", "nonnegative"),
    "backlash": Parameter(
        "dead-zone half-width of each drive, rad (per joint: [i])", "nonnegative"
    ),
    "spacecraft_mass": Parameter("the free-floating base's mass, kg (inertia scaled with it)"),
    "gain_scale": Parameter("factor on the adaptive law's adaptation rates γ (dsac, dmsac)"),
    "noise_q": Parameter("link-encoder noise std, rad (seeded by the run)", "nonnegative"),
    "noise_dq": Parameter("velocity noise std, rad/s (seeded by the run)", "nonnegative"),
}


class ArmStudy(Scenario):
    """Any arm's robustness study (module docstring).

    Parameters
    ----------
    robot : str
        A bundled or ``example-robot-data`` name, or a URDF path.
    controller : str, optional
        The law when the space does not vary ``controller``: one of :data:`ARM_LAWS`.
    duration : float, optional
        Run length, s (the demo's 1.5 periods by default, as ``fjmanip simulate``).
    **arm
        The arm options of :func:`fjmanip.arm_run.prepare_arm`: ``output``, ``lock``,
        ``keep``, ``chain``, ``end_effector``, ``gravity``, ``motor``, ``trajectory``,
        ``dt``, ``alpha``, ``q0``, ``base`` (given as names, paths and numbers, so that
        the study pickles).
    """

    parameters = ARM_PARAMETERS

    def __init__(
        self, robot: str, controller: str = "dsac", duration: float | None = None, **arm: Any
    ) -> None:
        ARM_PARAMETERS["controller"].check_value("controller", controller)
        unknown = set(arm) - {"output", "lock", "keep", "chain", "end_effector", "gravity",
                              "motor", "trajectory", "dt", "alpha", "q0", "base"}  # fmt: skip
        if unknown:
            raise ParameterError("ArmStudy", sorted(unknown), "arm options of prepare_arm")
        self.robot, self.controller, self.duration = str(robot), controller, duration
        self.arm = {k: v for k, v in arm.items() if v is not None}
        self.runs: dict[str, ArmRun] = {}
        self._designs: dict[str, ArmRun] = {}

    def joint_count(self) -> int:
        """The arm's joints (its URDF loaded once, to check per-joint indices)."""
        from ..robot.loading import load_robot

        if getattr(self, "_joints", None) is None:
            a = self.arm
            self._joints = load_robot(self.robot, end_effector=a.get("end_effector"),
                                      actuated_joints=a.get("keep"), lock=a.get("lock", ()),
                                      chain=a.get("chain")).n  # fmt: skip
        return int(self._joints)

    def prepare(self, space: ParameterSpace | None = None) -> ArmStudy:
        """Design each law the runs need, once, on the nominal plant.

        Parameters
        ----------
        space : ParameterSpace, optional
            The campaign's space (its ``controller`` grid); without one, this study's law.
        """
        laws = [self.controller] if space is None else list(
            dict.fromkeys(space.grid.get("controller", [self.controller]))
        )  # fmt: skip
        for law in laws:
            check_law(law, free_base=self._free_base)
            if space is not None and law not in ADAPTIVE_LAWS and "gain_scale" in space.names:
                raise ParameterError(
                    "gain_scale", law, "a study of dsac or dmsac alone (gain_scale scales "
                    f"the adaptation rates γ, which {law} does not have)",
                )  # fmt: skip
        for law in laws:
            if law not in self.runs:
                self.runs[law] = self._designed(law)
        motor = next(iter(self.runs.values())).plant.motor
        for name, side in (
            ("friction_scale", "friction"),
            ("motor_friction_scale", "motor_friction"),
        ):
            if space is not None and varies(dict.fromkeys(space.names), name):
                if getattr(motor, side).is_zero:
                    raise ParameterError(
                        name, f"{self.robot}'s plant has no {side.replace('_', '-')}",
                        "a plant with it to scale: give --motor (actuator cards or a TOML "
                        f"with [{side}])",
                    )  # fmt: skip
        return self

    @property
    def _free_base(self) -> bool:
        """Whether the arm is on a free-floating base (its ``base`` option)."""
        return str(self.arm.get("base", "fixed")).startswith("free-floating")

    def _adaptive(self, law: str) -> ArmRun:
        """The adaptive law's arm run, designed once (also the baselines' nominal arm)."""
        if law not in self._designs:
            self._designs[law] = prepare_arm(self.robot, law=law, duration=self.duration,
                                             **self.arm)  # fmt: skip
        return self._designs[law]

    def _designed(self, law: str) -> ArmRun:
        """The arm run of one law: an adaptive design, or a baseline on DMSAC's arm."""
        if law in ADAPTIVE_LAWS:
            return self._adaptive(law)
        return with_law(self._adaptive("dmsac"), law)

    def check(self, space: ParameterSpace) -> None:
        """Refuse unknown names, impossible ranges, a spacecraft mass on a fixed base."""
        super().check(space)
        if "spacecraft_mass" in space.names and not self._free_base:
            raise ParameterError("spacecraft_mass", "fixed base",
                                 "a free-floating base (--base free-floating)")  # fmt: skip

    def _run(self, point: Mapping[str, Any]) -> ArmRun:
        law = str(point.get("controller", self.controller))
        if law not in self.runs:
            raise ParameterError("controller", law, "a law this study was prepared for "
                                 "(call prepare(space) first)")  # fmt: skip
        return self.runs[law]

    def plant(self, point: Mapping[str, Any]) -> FlexibleJointPlant:
        """The true plant of one point: the nominal one with the point's changes.

        Parameters
        ----------
        point : mapping
            Parameter values by name.
        """
        nominal = self._run(point).plant
        link = nominal.link
        if "link_mass_scale" in point:
            link = scaled_link(link, float(point["link_mass_scale"]))
        if float(point.get("payload_mass", 0.0)) > 0:  # carried from t = 0: part of the arm
            link = PayloadCapture(time=0.0, mass=float(point["payload_mass"])).link_model(link)
        motor = perturbed_motor(nominal.motor, point)
        if isinstance(nominal, FreeFloatingPlant):
            sc = nominal.spacecraft
            if "spacecraft_mass" in point:
                m = float(point["spacecraft_mass"])
                sc = Spacecraft(m, np.asarray(sc.inertia) * (m / sc.mass), sc.mounting_position,
                                sc.mounting_rotation, sc.name)  # fmt: skip
            return FreeFloatingPlant(link, motor, sc, nominal.name)
        return FlexibleJointPlant(link, motor, nominal.name)

    def _controller(self, point: Mapping[str, Any]) -> Controller:
        run = self._run(point)
        g = float(point.get("gain_scale", 1.0))
        if g == 1.0:
            return run.controller
        law = str(point.get("controller", self.controller))
        if law not in ADAPTIVE_LAWS:
            raise ParameterError("gain_scale", law, "dsac or dmsac (adaptation rates to scale)")
        design = dataclasses.replace(run.design, gains=scaled_gains(run.design.gains, g))
        return controller_for(design, run.plant)

    def build(self, point: Mapping[str, Any], seed: int) -> ClosedLoop:
        """The loop of one point (the law designed on the nominal plant, run on the true one).

        Parameters
        ----------
        point : mapping
            Parameter values by name.
        seed : int
            The run's seed (for noise).
        """
        run = self._run(point)
        plant = self.plant(point)
        # at rest in the true plant's static equilibrium at q0, as a robot that held its arm
        # there: the nominal model's motor positions would start the true arm falling
        gravity = bool(np.any(np.asarray(plant.link.gravity) != 0))
        qm0 = plant.holding_motor_positions(run.q0) if gravity else run.qm0
        events: list[Event] = []
        nq, ndq = float(point.get("noise_q", 0.0)), float(point.get("noise_dq", 0.0))
        if nq or ndq:
            events.append(MeasurementNoise(std_q=nq, std_dq=ndq, seed=int(seed)))
        return build_loop(
            plant, self._controller(point), output=run.output,
            trajectory=run.trajectory, ideal_model=run.ideal_model, duration=run.duration,
            dt=run.dt, q0=run.q0, qm0=qm0, events=events,
        )  # fmt: skip

    def describe(self) -> dict[str, Any]:
        """The arm, its options, the law and the duration."""
        arm = {k: _plain(v) for k, v in self.arm.items()}
        return {"type": "ArmStudy", "robot": self.robot, "controller": self.controller,
                "duration": self.duration, "arm": arm}  # fmt: skip


def _plain(v: Any) -> Any:
    if isinstance(v, (str, int, float, bool)) or v is None:
        return v
    if isinstance(v, Sequence):
        return [_plain(x) for x in v]
    return str(v)
