"""The front door: :func:`simulate` a flexible-joint arm from a robot, a plant or a loop.

It resolves what the user left out, then builds the loop (:func:`fjmanip.loop.build_loop`)
and runs it on an engine. Defaults by arm:

* **the paper's arm** (``"paper_two_link"``): its nominal plant, its output (x, y) with
  α = 0.5, its ideal model, its square and 60 s (:mod:`fjmanip.paper`), so
  ``simulate("paper_two_link", paper_controller("dsac"))`` runs the paper's case;
* **an arm with a bundled motor layer** (``fjmanip.plant.arm_names()``): that motor layer
  (``result.metadata["defaults"]`` says so); output, ideal model and trajectory must be
  given;
* **any other arm**: a representative motor layer sized from its own link inertias
  (:func:`fjmanip.plant.representative_motor_layer`; the rule and its numbers are in the
  metadata); output, ideal model and trajectory must be given.

Generic code never applies the paper's numbers elsewhere.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .controllers.base import Controller, Measurement
from .errors import FjmanipError, ParameterError
from .loop.closed_loop import ClosedLoop, build_loop
from .loop.engine import run_loop
from .loop.events import Event
from .loop.ideal_model import IdealModel
from .loop.many import run_loops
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
from .plant.floating import FreeFloatingPlant
from .plant.representative import representative_motor_layer
from .plant.rigid import rigid_limit
from .plant.spacecraft import Spacecraft, parse_base
from .result.result import SimulationResult
from .robot.link_model import LinkModel
from .robot.loading import RobotSource, as_link_model

__all__ = ["default_plant", "simulate", "simulate_many"]


def default_plant(link: LinkModel) -> tuple[FlexibleJointPlant, str]:
    """The plant :func:`simulate` uses when none is given, and where it came from.

    Parameters
    ----------
    link : LinkModel
        The arm.

    Returns
    -------
    plant : FlexibleJointPlant
        The paper's nominal plant on its arm, a bundled motor layer where one exists, else
        :func:`~fjmanip.plant.representative_motor_layer`'s.
    source : str
        Where it came from (goes into ``metadata["defaults"]``).
    """
    if link.name == PAPER.robot:
        return plant_from_name("nominal", link), "the paper's nominal plant (fjmanip.paper)"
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


def _resolve_plant(robot: Any, plant: FlexibleJointPlant | str | None) -> tuple[Any, str | None]:
    """(plant, where its defaults came from) for the first two arguments of simulate."""
    if isinstance(robot, FlexibleJointPlant):
        if plant is not None and plant is not robot:
            raise ParameterError("plant", plant, "omitted when the first argument is a plant")
        return robot, None
    link = as_link_model(robot)
    if plant is None:
        return default_plant(link)
    if isinstance(plant, FlexibleJointPlant):
        other = plant.link
        same = other is link or (
            other.model == link.model
            and np.array_equal(other.gravity, link.gravity)
            and other.end_effector == link.end_effector
        )
        if not same:
            raise ParameterError(
                "plant",
                f"a plant built on {other.name!r} (joints {other.joint_names})",
                f"built on the robot passed, {link.name!r} (joints {link.joint_names}); pass "
                "the plant alone, simulate(plant, controller, ...), or build it on this robot",
            )
        return plant, None
    if plant == "rigid":
        base, source = default_plant(link)
        return rigid_limit(base), f"the rigid limit (13)-(14) of {source}"
    if isinstance(plant, str):
        return plant_from_name(plant, link), f"the paper's {plant!r} plant on every joint"
    raise ParameterError("plant", plant, "a FlexibleJointPlant, a paper plant name or None")


def simulate(
    robot: RobotSource | LinkModel | FlexibleJointPlant | ClosedLoop,
    controller: Controller | Callable[[float, Measurement], ArrayLike] | None = None,
    *,
    plant: FlexibleJointPlant | str | None = None,
    trajectory: Trajectory | None = None,
    duration: float | None = None,
    dt: float = 1e-3,
    q0: ArrayLike | None = None,
    dq0: ArrayLike | None = None,
    qm0: ArrayLike | None = None,
    dqm0: ArrayLike | None = None,
    output: Output | None = None,
    ideal_model: IdealModel | None = None,
    x_m0: ArrayLike | None = None,
    substeps: int | str = "auto",
    backend: str = "auto",
    engine: str = "auto",
    sensors: str = "link",
    base: str | Spacecraft | None = None,
    profile: bool = False,
    log_every: int = 1,
    divergence_limit: float = 1e6,
    progress: Callable[[float, float], None] | None = None,
    events: Sequence[Event] = (),
) -> SimulationResult:
    """Simulate a flexible-joint arm in closed loop.

    Parameters
    ----------
    robot : str, pathlib.Path, pinocchio.Model, LinkModel, FlexibleJointPlant or ClosedLoop
        The arm: a URDF path, a bundled or ``example-robot-data`` name, a Pinocchio
        model, a loaded :class:`~fjmanip.robot.LinkModel`, a plant, or a loop built
        with :func:`fjmanip.loop.build_loop` (then only ``engine``, ``profile`` and
        ``progress`` apply).
    controller : Controller or callable
        A :class:`~fjmanip.controllers.Controller`, or any
        ``controller(t, measurement) -> tau`` returning shape (n,) N·m.
    plant : FlexibleJointPlant or str, optional
        A plant built on ``robot``; one of the paper's ``"nominal"``, ``"soft"``,
        ``"nonlinear"`` (``"nonlinear:consistent"`` adds the rotor inertia to M), whose
        per-joint motor parameters are then applied to every joint; ``"rigid"``: the
        rigid limit (13)–(14) of the arm's default plant; or ``None``: the arm's default
        (module docstring).
    trajectory : Trajectory, optional
        Commanded output positions; required except on the paper's arm (its square).
    duration : float, optional
        Simulated time, s; required except on the paper's arm (60 s) or with a
        trajectory of finite length (its ``duration``).
    dt : float, optional
        Sample period of control, logging and the ideal model, s (1 kHz by default);
        the controller's own ``sample_time`` must be an integer multiple of it.
    q0, dq0, qm0, dqm0 : array_like, optional
        Initial state, shape (n,) each. ``q0`` defaults to the inverse kinematics of
        the trajectory's start; ``qm0`` to ``q0`` (no spring deflection); rates to 0.
    output : Output, optional
        The output y = α x + ẋ; required except on the paper's arm ((x, y), α = 0.5).
    ideal_model : IdealModel, optional
        Eq. (7); required except on the paper's arm (ω_n = 10 rad/s, ζ = 0.9).
    x_m0 : array_like, optional
        Ideal-model initial state; [x_rd(0); ẋ_rd(0)] by default.
    substeps : int or "auto", optional
        RK4 steps per sample (h = dt / substeps); ``"auto"`` (default) from the plant's
        fastest linearised mode (:func:`fjmanip.loop.closed_loop.auto_substeps`). It picks
        one on the paper's six cases at 1 kHz, where one step stays within 2.2e-8 rad of
        four over the whole run.
    backend : str, optional
        The plant stepper (:func:`fjmanip.steppers.make_stepper`): ``"auto"`` (the
        compiled one when built and covering the plant), ``"native"`` or ``"numpy"``;
        the one used is in ``result.metadata["backend"]``.
    engine : str, optional
        The loop engine (:data:`fjmanip.loop.ENGINES`); ``"auto"`` by default.
    sensors : {"link", "motor"}, optional
        Where the output's angles are measured: ``"link"`` (default, Sec. II.B and
        BENCHMARK.md: x_r, ẋ_r and J from q, q̇) or ``"motor"`` (collocated encoders).
        The fast term (19) always uses q̇ − q̇_m.
    base : str or Spacecraft, optional
        ``"fixed"`` (default: the paper's stabilised platform), ``"free-floating"`` (the
        arm on :func:`~fjmanip.plant.representative_spacecraft`), ``"free-floating:MASS"``
        (that cube with MASS kg) or a :class:`~fjmanip.plant.Spacecraft`; the free base
        runs on the Python engine with the Lie-group stepper.
    profile : bool, optional
        Record the wall time spent in each part of the loop in
        ``result.metadata["timing_s"]``.
    log_every : int, optional
        Keep one sample in ``log_every`` in the result (the loop still runs at ``dt``).
    divergence_limit : float, optional
        A state or torque entry beyond this magnitude counts as divergence, > 0.
    progress : callable, optional
        Called as ``progress(t, duration)`` about every simulated second.
    events : sequence of Event, optional
        Timed off-nominal events (:mod:`fjmanip.loop.events`): payload capture,
        stiffness degradation, torque saturation, noise, quantisation, delay.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationDiverged
        With the time, the quantity and the partial result in ``.result``.
    DimensionError, WorkspaceError, ParameterError
        On inconsistent or missing inputs, before anything is simulated.
    """
    if isinstance(robot, ClosedLoop):
        return run_loop(robot, engine, profile=profile, progress=progress)
    if controller is None:
        raise ParameterError("controller", None, "a Controller or callable(t, measurement)")
    fjp, source = _resolve_plant(robot, plant)
    spacecraft = parse_base(base, fjp.link)
    if spacecraft is not None and not fjp.floating:
        fjp = FreeFloatingPlant(fjp.link, fjp.motor, spacecraft, fjp.name)
    notes: dict[str, Any] = {"defaults": {"plant": source}} if source else {}
    if output is not None:
        output.check_square(fjp.link)  # binds a JointSpaceOutput to the arm, too
    if fjp.link.name == PAPER.robot:
        output = paper_output() if output is None else output
        ideal_model = paper_ideal_model(output.dim) if ideal_model is None else ideal_model
        trajectory = paper_trajectory() if trajectory is None else trajectory
        duration = PAPER.duration if duration is None else duration
    missing = [k for k, v in (("output", output), ("trajectory", trajectory)) if v is None]
    missing += ["ideal_model"] if ideal_model is None else []
    if duration is None:
        duration = getattr(trajectory, "duration", None)
        missing += ["duration"] if duration is None else []
    if missing:
        raise ParameterError(
            ", ".join(missing),
            None,
            f"given for {fjp.link.name!r}: defaults exist for the paper's arm only (e.g. "
            "output=JointSpaceOutput(alpha=1.0), trajectory=PolylineTrajectory(...), "
            "ideal_model=IdealModel.second_order(m, omega_n, zeta, output.alpha))",
        )
    assert output is not None and trajectory is not None and ideal_model is not None
    assert duration is not None
    loop = build_loop(
        fjp,
        controller,
        output=output,
        trajectory=trajectory,
        ideal_model=ideal_model,
        duration=float(duration),
        dt=dt,
        q0=q0,
        dq0=dq0,
        qm0=qm0,
        dqm0=dqm0,
        x_m0=x_m0,
        substeps=substeps,
        backend=backend,
        sensors=sensors,
        log_every=log_every,
        divergence_limit=divergence_limit,
        notes=notes,
        events=events,
    )
    return run_loop(loop, engine, profile=profile, progress=progress)


def simulate_many(
    loops: Sequence[ClosedLoop],
    *,
    engine: str = "auto",
    workers: int = 2,
    progress: Callable[[int, int], None] | None = None,
) -> list[SimulationResult | FjmanipError]:
    """Run many closed loops at once on a thread pool (:func:`fjmanip.loop.run_loops`).

    Build each loop with :func:`fjmanip.build_loop`. On the compiled engine the runs
    proceed in parallel (it releases the GIL). Results come in order; a run that failed
    gives its exception instead (a :class:`SimulationDiverged` carries its partial
    result), without stopping the others.

    Parameters
    ----------
    loops : sequence of ClosedLoop
        The loops.
    engine : str, optional
        The loop engine; ``"auto"`` by default.
    workers : int, optional
        Threads.
    progress : callable, optional
        Called as ``progress(done, total)`` after each run.
    """
    return run_loops(loops, engine, workers=workers, progress=progress)
