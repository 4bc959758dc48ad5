"""The front door: :func:`simulate` a flexible-joint arm from a robot, a plant or a loop.

One call covers every run:

* **a controller of one's own** (a :class:`~fjmanip.controllers.Controller` or a callable):
  ``simulate(robot, controller, output=..., trajectory=..., ideal_model=...)`` resolves
  what is left out, builds the loop (:func:`fjmanip.loop.build_loop`) and runs it;
* **designed gains** (``controller="dsac"`` or ``"dmsac"``): the any-arm design of
  :mod:`fjmanip.arm_run` — the arm's plant, an output (joint space by default), the demo
  path fitted to the arm (or the given trajectory), and DSAC/DMSAC gains designed from the
  nominal model and verified in closed loop — then the run; any other law of
  :data:`~fjmanip.arm_laws.ARM_LAWS` (``"torque_pbc"``, ``"feedback_linearization"``,
  ...) is designed by its rule on DMSAC's arm (:func:`fjmanip.arm_run.with_law`).

Defaults by arm: its :class:`~fjmanip.presets.Preset` where one exists (the paper's arm
``"paper_two_link"``: its nominal plant, output (x, y) with α = 0.5, ideal model, square
and 60 s, so ``simulate("paper_two_link", paper_controller("dsac"))`` is the paper's case);
the plant of :func:`~fjmanip.presets.default_plant` (a bundled motor layer, else the
representative one) otherwise, with output, ideal model and trajectory to be given for a
controller of one's own. ``preset=None`` turns the preset off.

Every result carries its summary (``result.summary()``: the fields of ``fjmanip
simulate``'s ``summary.json``, with the verdict ``ok``, ``unverified``, ``diverged`` or
``failed``). **A run that diverges raises** :class:`~fjmanip.errors.SimulationDiverged`
(a law that fails, :class:`~fjmanip.errors.ControllerError`), with the time, the quantity
and the partial result — summary included — in ``.result``: the one way a divergence is
reported, for every kind of run.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .arm_laws import ARM_LAWS
from .arm_run import arm_summary, prepare_arm, run_arm_loop, run_fields, verdict
from .controllers.base import Controller, Measurement
from .errors import FjmanipError, ParameterError
from .loop.closed_loop import ClosedLoop, build_loop
from .loop.engine import run_loop
from .loop.events import Event
from .loop.ideal_model import IdealModel
from .loop.many import run_loops
from .loop.trajectories import Trajectory
from .observers.suite import Sensors
from .outputs.base import Output
from .paper.preset import plant_from_name
from .plant.base import FlexibleJointPlant
from .plant.floating import FreeFloatingPlant
from .plant.rigid import rigid_limit
from .plant.spacecraft import Spacecraft, parse_base
from .presets import Preset, default_plant, preset_for
from .result.result import SimulationResult
from .robot.link_model import LinkModel
from .robot.loading import RobotSource, as_link_model

__all__ = ["default_plant", "simulate", "simulate_many"]

#: The laws :func:`simulate` designs for the arm when ``controller`` names one.
DESIGNED_LAWS = ARM_LAWS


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
    controller: Controller | Callable[[float, Measurement], ArrayLike] | str | None = None,
    *,
    plant: FlexibleJointPlant | str | None = None,
    trajectory: Trajectory | None = None,
    duration: float | None = None,
    dt: float = 1e-3,
    q0: ArrayLike | None = None,
    dq0: ArrayLike | None = None,
    qm0: ArrayLike | None = None,
    dqm0: ArrayLike | None = None,
    output: Output | str | None = None,
    ideal_model: IdealModel | None = None,
    x_m0: ArrayLike | None = None,
    substeps: int | str = "auto",
    backend: str = "auto",
    engine: str = "auto",
    sensors: str | Sensors = "link",
    base: str | Spacecraft | None = None,
    profile: bool = False,
    log_every: int = 1,
    divergence_limit: float = 1e6,
    progress: Callable[[float, float], None] | None = None,
    events: Sequence[Event] = (),
    preset: Preset | str | None = "auto",
    gravity: bool | Sequence[float] = False,
    motor: str | Path | None = None,
    log: Callable[[str], None] | None = None,
) -> SimulationResult:
    """Simulate a flexible-joint arm in closed loop.

    Parameters
    ----------
    robot : str, pathlib.Path, pinocchio.Model, LinkModel, FlexibleJointPlant or ClosedLoop
        The arm: a URDF path, a bundled or ``example-robot-data`` name, a Pinocchio
        model, a loaded :class:`~fjmanip.robot.LinkModel`, a plant, or a loop built
        with :func:`fjmanip.loop.build_loop` (then only ``engine``, ``profile`` and
        ``progress`` apply).
    controller : Controller, callable or str
        A :class:`~fjmanip.controllers.Controller`, any ``controller(t, measurement) ->
        tau`` returning shape (n,) N·m, or the name of a law of
        :data:`~fjmanip.arm_laws.ARM_LAWS`, then designed for this arm
        (:func:`fjmanip.arm_run.prepare_arm`; module docstring): DSAC and DMSAC with
        gains verified in closed loop, a baseline by its rule.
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
    output : Output or str, optional
        The output y = α x + ẋ; required for a controller of one's own except with a
        preset (the paper's arm: (x, y), α = 0.5). With designed gains also
        ``"joint"`` (the default there) or ``"task:x,y,z,rx,ry,rz"`` (any subset).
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
    sensors : str or Sensors, optional
        What the robot measures. ``"link"`` (default, Sec. II.B and BENCHMARK.md: the
        whole state, x_r, ẋ_r and J from q, q̇) or ``"motor"`` (the whole state, the
        output from the motor angles); the fast term (19) always uses q̇ − q̇_m. Or a
        :class:`~fjmanip.observers.Sensors`, or its string of words joined by "+"
        (:data:`~fjmanip.observers.SENSOR_WORDS`: ``"motor-encoders"``,
        ``"motor-encoders+torque-sensors+kalman"``,
        ``"link-encoders+motor-encoders+differences"``): the controller then gets only
        what those sensors read, the rest from an observer (the Nicosia–Tomei observer by
        default) or the encoders' differences (:meth:`~fjmanip.observers.Sensors.wrap`);
        with designed gains too (designed and verified on the whole state).
    base : str or Spacecraft, optional
        ``"fixed"`` (default: the paper's stabilised platform), ``"free-floating"`` (the
        arm on :func:`~fjmanip.plant.representative_spacecraft`), ``"free-floating:MASS"``
        (that cube with MASS kg) or a :class:`~fjmanip.plant.Spacecraft`; the free base
        is stepped by RKMK4 (compiled, or :class:`~fjmanip.steppers.LieRK4Stepper`).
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
    preset : Preset, str or None, optional
        The arm's defaults (:func:`fjmanip.presets.preset_for`): ``"auto"`` (its entry
        in :data:`fjmanip.presets.PRESETS`, if any), a name there, a
        :class:`~fjmanip.presets.Preset`, or ``None``.
    gravity : bool or sequence of float, optional
        Designed gains only: gravity on the arm (``True``: −z, 9.81 m/s²; or a vector)
        with the model-based compensation g(q) in the law.
    motor : str or pathlib.Path, optional
        Designed gains only: a motor-layer TOML file for the plant.
    log : callable, optional
        Designed gains only: called with progress lines of the design.

    Returns
    -------
    SimulationResult
        With ``result.summary()``.

    Raises
    ------
    SimulationDiverged
        With the time, the quantity and the partial result in ``.result``.
    DimensionError, WorkspaceError, ParameterError
        On inconsistent or missing inputs, before anything is simulated.
    """
    _check_times(dt, duration)
    if isinstance(robot, ClosedLoop):
        return run_loop(robot, engine, profile=profile, progress=progress)
    if controller is None:
        raise ParameterError(
            "controller",
            None,
            "a Controller, a callable(t, measurement) or a law's name, e.g. 'dsac'",
        )
    if isinstance(controller, str):
        if controller not in DESIGNED_LAWS:
            raise ParameterError(
                "controller", controller, f"a Controller, a callable or one of {DESIGNED_LAWS}"
            )
        if plant is not None or events or ideal_model is not None:
            raise ParameterError(
                "plant, ideal_model, events", None,
                "left out with designed gains (they are the design's); give motor=... for "
                "the plant's data, or build the loop yourself (fjmanip.build_loop)",
            )  # fmt: skip
        dropped = [name for name, value, default in (
            ("dq0", dq0, None), ("qm0", qm0, None), ("dqm0", dqm0, None), ("x_m0", x_m0, None),
            ("log_every", log_every, 1), ("divergence_limit", divergence_limit, 1e6),
            ("preset", preset, "auto"),
        ) if not (value is default or (default is not None and value == default))]  # fmt: skip
        if dropped:
            raise ParameterError(
                ", ".join(dropped), None,
                f"left out with designed gains ({controller!r}): the design sets the start at "
                "rest at q0 and its own run settings; build the loop yourself "
                "(fjmanip.build_loop) to set them",
            )  # fmt: skip
        return _designed(robot, controller, output=output, trajectory=trajectory,
                         duration=duration, dt=dt, q0=q0, base=base, gravity=gravity,
                         motor=motor, log=log, engine=engine, profile=profile,
                         progress=progress, substeps=substeps, backend=backend,
                         sensors=sensors)  # fmt: skip
    if isinstance(output, str):
        raise ParameterError("output", output, "an Output (strings go with designed gains)")
    if motor is not None or (gravity is not False and not _no_gravity(gravity)):
        raise ParameterError(
            "motor" if motor is not None else "gravity", motor if motor is not None else gravity,
            "left out with a controller of your own: they build the designed laws' plant; "
            "give plant=FlexibleJointPlant(load_robot(robot, gravity=...), load_motor_layer(...))",
        )  # fmt: skip
    fjp, source = _resolve_plant(robot, plant)
    spacecraft = parse_base(base, fjp.link)
    if spacecraft is not None and not fjp.base.free:
        fjp = FreeFloatingPlant(fjp.link, fjp.motor, spacecraft, fjp.name)
    notes: dict[str, Any] = {"defaults": {"plant": source}} if source else {}
    chosen = preset_for(fjp.link, preset)
    if chosen is not None and output is None:
        output = chosen.output()
    if output is not None:
        output.check_square(fjp.link)  # binds a JointSpaceOutput to the arm, too
    if chosen is not None:
        assert output is not None
        ideal_model = chosen.ideal_model(output.dim) if ideal_model is None else ideal_model
        trajectory = chosen.trajectory() if trajectory is None else trajectory
        duration = chosen.duration if duration is None else duration
        notes.setdefault("defaults", {})["preset"] = chosen.name
    missing = [k for k, v in (("output", output), ("trajectory", trajectory)) if v is None]
    missing += ["ideal_model"] if ideal_model is None else []
    if duration is None:
        duration = getattr(trajectory, "duration", None)
        missing += ["duration"] if duration is None else []
    if missing:
        raise ParameterError(
            ", ".join(missing),
            None,
            f"given for {fjp.link.name!r}: defaults exist for an arm with a preset only "
            "(fjmanip.presets.PRESETS: the paper's arm), e.g. "
            "output=JointSpaceOutput(alpha=1.0), trajectory=PolylineTrajectory(...), "
            "ideal_model=IdealModel.second_order(m, omega_n, zeta, output.alpha); or let "
            "fjmanip design the gains: simulate(robot, 'dsac')",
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
    try:
        result = run_loop(loop, engine, profile=profile, progress=progress)
    except FjmanipError as exc:
        partial = getattr(exc, "result", None)
        if isinstance(partial, SimulationResult):
            _attach_summary(partial, fjp.link)
        raise
    return _attach_summary(result, fjp.link)


def _attach_summary(result: SimulationResult, link: LinkModel) -> SimulationResult:
    """Put the run's summary (a controller of one's own: no design) into its metadata."""
    fields = run_fields(result, link)
    status, why = verdict(result, None, fields["rms_error_share_of_travel"])
    result.metadata["summary"] = {
        "robot": link.name, "urdf": link.source.get("urdf"), "n_joints": link.n,
        "end_effector": link.end_effector, "status": status,
        "simulation_status": result.status, "diverged_at_s": result.diverged_at, **fields,
        "duration_s": result.metadata.get("duration"), "checks": {"flags": why},
    }  # fmt: skip
    return result


def _no_gravity(gravity: Any) -> bool:
    """Whether a gravity option (a flag or a vector) means none."""
    if isinstance(gravity, bool):
        return not gravity
    try:
        return bool(np.all(np.asarray(gravity, float) == 0.0))
    except (TypeError, ValueError):
        return False


def _check_times(dt: Any, duration: Any) -> None:
    """The sample period and the duration: finite positive seconds, one sample or more."""
    for name, value in (("dt", dt), ("duration", duration)):
        if value is None and name == "duration":
            continue
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
            raise ParameterError(name, value, "a number of seconds (--" + name + ")")
        if not (np.isfinite(value) and value > 0):
            raise ParameterError(name, value, f"finite and > 0, s (--{name})")
    if duration is not None and duration < dt:
        raise ParameterError("duration", duration, f"at least one sample, dt = {dt:g} s "
                             "(--duration, --dt)")  # fmt: skip


def _designed(robot: Any, law: str, *, log: Callable[[str], None] | None, engine: str,
              profile: bool, progress: Callable[[float, float], None] | None,
              substeps: int | str, backend: str, sensors: str | Sensors,
              **options: Any) -> SimulationResult:  # fmt: skip
    """Design the law for the arm (:func:`fjmanip.arm_run.prepare_arm`) and run."""
    output = options.pop("output")
    trajectory = options.pop("trajectory")
    run = prepare_arm(
        robot, output=output if output is not None else "joint", law=law,
        trajectory=trajectory if trajectory is not None else "demo", log=log, **options,
    )  # fmt: skip
    if log is not None:
        log(f"running {run.duration:g} s ...")
    try:
        result = run_arm_loop(run, engine=engine, profile=profile, progress=progress,
                              substeps=substeps, backend=backend, sensors=sensors)  # fmt: skip
    except FjmanipError as exc:  # a divergence or a failed law: the partial result's summary
        partial = getattr(exc, "result", None)
        if isinstance(partial, SimulationResult):
            partial.metadata["summary"] = arm_summary(run, partial, partial.diverged_at)
        raise
    result.metadata["summary"] = arm_summary(run, result, None)
    return result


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
