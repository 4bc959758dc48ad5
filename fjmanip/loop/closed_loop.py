"""The closed loop as a value: every resolved, validated piece of one run.

A :class:`ClosedLoop` holds the plant, output, ideal model (with its discretisation),
trajectory, controller, sample times and initial state. It can be inspected, copied
(:meth:`ClosedLoop.copy`) and pickled (when its controller can), and runs on any engine
(:func:`fjmanip.loop.engine.run_loop`): one loop description, several engines. Build one with
:func:`build_loop`, which checks everything before anything is simulated.

Per control sample k (period dt, t_k = k dt) an engine:

1. measures the link side (q, q̇) and the motors (q_m, q̇_m);
2. evaluates the output x, ẋ, J_y and y = α x + ẋ (6);
3. commands u_m = [x_rd(t_k); ẋ_rd(t_k)], ideal output y_m = C_m x_m (7b), e_y (8);
4. calls the controller (every ``controller_hold`` samples; τ held in between);
5. integrates the plant over [t_k, t_k + dt] with τ held, by ``substeps`` steps;
6. advances the ideal model by its exact zero-order-hold discretisation.
"""

from __future__ import annotations

import copy
import os
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..controllers.base import CallableController, Controller, LoopDimensions, Measurement
from ..errors import DimensionError, MemoryLimitError, ParameterError, SamplingWarning
from ..observers.suite import Sensors
from ..outputs.base import Output
from ..outputs.kinematics import inverse_kinematics
from ..plant.base import FlexibleJointPlant
from ..plant.linearization import fastest_mode, fastest_oscillation
from ..steppers.native import native_ideal_states
from ..versions import versions
from .events import Event
from .ideal_model import DiscreteIdealModel, IdealModel
from .trajectories import Trajectory
from .workspace import check_workspace

__all__ = [
    "AUTO_STEP_LIMIT",
    "LOADED_AFTER_CHECK",
    "MEMORY_SHARE",
    "SENSORS",
    "TRANSIENT_FRACTION",
    "ClosedLoop",
    "auto_substeps",
    "build_loop",
    "check_memory",
    "memory_budget",
    "process_memory",
    "run_memory",
]

#: Where the output's angles can be measured.
SENSORS: tuple[str, ...] = ("link", "motor")


@dataclass(frozen=True, eq=False)
class ClosedLoop:
    """One closed-loop run, fully specified (build it with :func:`build_loop`).

    Attributes
    ----------
    plant : FlexibleJointPlant
        The arm.
    controller : Controller
        The control law (reset by the engine at the start of every run).
    output : Output
        y = α x + ẋ, square (m = n).
    ideal_model : IdealModel
        Eq. (7).
    discrete_ideal_model : DiscreteIdealModel
        Its exact zero-order-hold discretisation at ``dt``.
    trajectory : Trajectory
        The commanded x_rd(t), ẋ_rd(t).
    dt : float
        Sample period of control, logging and the ideal model, s.
    samples : int
        Number of samples N (duration N dt).
    controller_hold : int
        The controller runs every ``controller_hold`` samples (its own period).
    substeps : int
        Plant steps per sample.
    backend : str
        The plant stepper's backend name (or ``"auto"``).
    sensors : str
        ``"link"`` or ``"motor"``: where the output's angles are measured.
    log_every : int
        Keep one sample in ``log_every`` in the result.
    divergence_limit : float
        A state or torque entry beyond this magnitude counts as divergence.
    z0 : numpy.ndarray
        Initial plant state [q, q_m, q̇, q̇_m], shape (4n,).
    x_m0 : numpy.ndarray
        Initial ideal-model state, shape (n_m,).
    notes : mapping
        Extra metadata for the result (e.g. which defaults were applied).
    events : tuple of Event
        Off-nominal scenario events (:mod:`fjmanip.loop.events`).
    """

    plant: FlexibleJointPlant
    controller: Controller
    output: Output
    ideal_model: IdealModel
    discrete_ideal_model: DiscreteIdealModel
    trajectory: Trajectory
    dt: float
    samples: int
    controller_hold: int
    substeps: int
    backend: str
    sensors: str
    log_every: int
    divergence_limit: float
    z0: NDArray[np.float64]
    x_m0: NDArray[np.float64]
    notes: Mapping[str, Any] = field(default_factory=dict)
    events: tuple[Event, ...] = ()

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.plant.n

    @property
    def duration(self) -> float:
        """Simulated time N dt, s."""
        return self.samples * self.dt

    def dimensions(self) -> LoopDimensions:
        """The sizes the controller is reset with."""
        im, hold = self.ideal_model, self.controller_hold
        return LoopDimensions(
            self.n, self.output.dim, im.n_m, im.p_m, self.dt * hold, -(-self.samples // hold)
        )

    def reference(self) -> tuple[NDArray[np.float64], ...]:
        """(t, u_m, x_m, y_m) at every sample, shapes (N,), (N, p_m), (N, n_m), (N, m).

        The reference does not depend on the plant: the command u_m = [x_rd; ẋ_rd], the
        ideal model's state sequence by its exact discretisation (the compiled recursion
        when the extension is built, else the blocked NumPy evaluation of
        :meth:`DiscreteIdealModel.states`; they agree to rounding), and y_m = C_m x_m.
        Every engine runs on this same reference.
        """
        t: NDArray[np.float64] = np.arange(self.samples, dtype=float) * self.dt
        U = self.trajectory.command_many(t)
        disc, C = self.discrete_ideal_model, self.ideal_model.C
        compiled = native_ideal_states(disc.Phi, disc.Gamma, C, self.x_m0, U)
        if compiled is not None:
            return t, U, *compiled
        XM = disc.states(self.x_m0, U)
        return t, U, XM, XM @ C.T

    def copy(self) -> ClosedLoop:
        """A deep copy (its own controller state, plant and buffers)."""
        return copy.deepcopy(self)

    def describe(self) -> dict[str, Any]:
        """The run's metadata: every piece's parameters and the loop settings."""
        im = self.ideal_model
        return {
            "plant": self.plant.describe(),
            "controller": self.controller.describe(),
            "output": self.output.describe(),
            "ideal_model": {"A_m": im.A, "B_m": im.B, "C_m": im.C},
            "trajectory": self.trajectory.describe(),
            "duration": self.duration,
            "dt": self.dt,
            "substeps": self.substeps,
            "controller_hold": self.controller_hold,
            "log_every": self.log_every,
            "sensors": self.sensors,
            "divergence_limit": self.divergence_limit,
            "integrator": "classical RK4, fixed step dt/substeps, zero-order hold on tau",
            "z0": self.z0.copy(),
            "x_m0": self.x_m0.copy(),
            "versions": versions(),
            "events": [e.describe() for e in self.events],
            **dict(self.notes),
        }


def _as_controller(controller: Controller | Callable[..., Any]) -> Controller:
    if isinstance(controller, Controller):
        return controller
    if callable(controller):
        return CallableController(controller)
    raise ParameterError("controller", controller, "a Controller or callable(t, measurement)")


#: The automatic rule keeps h |λ|max at most this (RK4's stability bound on the imaginary
#: axis is 2√2 ≈ 2.83: a margin of about 2.8, and accurate oscillation of the mode).
AUTO_STEP_LIMIT = 1.0


def auto_substeps(
    plant: FlexibleJointPlant, z0: NDArray[np.float64], dt: float
) -> tuple[int, dict[str, Any]]:
    """RK4 steps per sample from the plant's fastest linearised mode at the start.

    substeps = max(1, ⌈|λ|max dt / AUTO_STEP_LIMIT⌉). Warns (:class:`SamplingWarning`)
    when a lightly damped mode (:func:`~fjmanip.plant.linearization.fastest_oscillation`:
    a resonance, not a friction's or damper's fast decay) is beyond π/dt, the fastest the
    control rate can represent.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    z0 : numpy.ndarray
        The initial state.
    dt : float
        Sample period, s.
    """
    lam = fastest_mode(plant, z0)
    n = max(1, int(np.ceil(lam * dt / AUTO_STEP_LIMIT)))
    nyquist = np.pi / dt
    osc = fastest_oscillation(plant, z0)
    info = {
        "rule": f"max(1, ceil(|lambda|max dt / {AUTO_STEP_LIMIT})) at the initial state",
        "fastest_mode_rad_s": lam,
        "fastest_oscillation_rad_s": osc,
        "nyquist_rad_s": nyquist,
        "h_times_lambda": lam * dt / n,
    }
    if osc > nyquist:
        warnings.warn(
            f"the plant's fastest resonance, {osc:.4g} rad/s, is beyond pi/dt = {nyquist:.4g} "
            f"rad/s, the fastest the {1 / dt:g} Hz control loop can represent: the "
            f"controller cannot act on it ({n} RK4 steps per sample integrate it); raise "
            "the control rate, or soften the springs or add rotor inertia",
            SamplingWarning,
            stacklevel=3,
        )
    return n, info


def _positive_int(name: str, value: int) -> int:
    if int(value) != value or value < 1:
        raise ParameterError(name, value, "a positive integer")
    return int(value)


def _hold(ctrl: Controller, dt: float) -> int:
    """Samples per controller period (1 unless the controller has its own)."""
    if ctrl.sample_time is None:
        return 1
    ratio = ctrl.sample_time / dt
    hold = round(ratio)
    if hold < 1 or abs(ratio - hold) > 1e-9 * max(1.0, ratio):
        k = max(1, int(np.ceil(ratio)))
        lo, hi = max(1, int(np.floor(ratio))), max(1, k)
        periods = f"{lo * dt:.6g} s" + (f" or {hi * dt:.6g} s" if hi != lo else "")
        raise ParameterError(
            "controller.sample_time",
            ctrl.sample_time,
            f"an integer multiple of dt = {dt:g} s: use dt = {ctrl.sample_time / k:.6g} s "
            f"(sample_time / {k}), or a controller period of {periods}",
        )
    return int(hold)


def _bytes_text(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            return f"{n:.1f} {unit}"
        n /= 1024.0
    return f"{n:.1f} TiB"  # pragma: no cover


def _physical_memory() -> int:
    """Bytes of physical memory (a large number where the platform does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        return 1 << 62


#: The share added to a run's arrays for the copies made while the result is assembled,
#: summarised and saved (measured at 10–25 % of the arrays on the paper's arm, UR5 and a
#: planar three-link arm; ``tests/loop/test_memory.py`` checks estimate ≥ peak RSS).
TRANSIENT_FRACTION = 0.3

#: Bytes a run takes beyond its arrays: the modules it loads after the check (plotting,
#: file writing) and the figures' canvases (measured at 50–90 MB).
LOADED_AFTER_CHECK = 128 * 2**20


def process_memory() -> int:
    """The resident memory of the running process, bytes (0 where the platform does not say)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * int(os.sysconf("SC_PAGE_SIZE"))
    except (OSError, ValueError, IndexError, AttributeError):
        return 0


#: The share of the machine's memory a run or a campaign's rows may take, with what the
#: process already holds.
MEMORY_SHARE = 0.8


def memory_budget(available: int | None = None) -> tuple[int, int, float]:
    """(the machine's bytes, the bytes this process holds, the bytes left to a new need).

    The budget is :data:`MEMORY_SHARE` of the machine's physical memory less what the
    process holds now; with ``available`` (a stated budget) that share of it, the process
    not counted.

    Parameters
    ----------
    available : int, optional
        Bytes available, in place of the machine's memory.
    """
    avail = _physical_memory() if available is None else int(available)
    held = process_memory() if available is None else 0
    return avail, held, MEMORY_SHARE * avail - held


def run_memory(
    samples: int,
    log_every: int,
    n: int,
    m: int,
    n_m: int,
    p_m: int,
    controller_bytes: int = 0,
    state_size: int | None = None,
    extra_columns: int = 0,
) -> int:
    """Bytes a run holds at its peak, beyond what the process held before it.

    Every array the run keeps, counted from the loop's sizes: the reference (t, u_m, x_m,
    y_m at every sample), one logged row per ``log_every`` samples (the state, the torque,
    the output's x and ẋ, the end effector, the derived y, e_y and joint torque, and any
    ``extra_columns``), the controller's logs, plus :data:`TRANSIENT_FRACTION` of all that
    for the copies made after the run (the result's own arrays, metrics, the summary, the
    file written), and :data:`LOADED_AFTER_CHECK` for what the run loads and draws.

    Parameters
    ----------
    samples, log_every : int
        Samples of the run and the log decimation.
    n, m, n_m, p_m : int
        Joints, outputs, ideal-model states and inputs.
    controller_bytes : int, optional
        The controller's own logs (:meth:`fjmanip.Controller.log_bytes`).
    state_size : int, optional
        The plant's state size (4n by default; more with a free base or internal states).
    extra_columns : int, optional
        Further logged columns per row (a geared motor side's angle and torque, a torque
        sensor's reading).
    """
    fixed, per_row = _memory_parts(samples, n, m, n_m, p_m, controller_bytes, state_size,
                                   extra_columns)  # fmt: skip
    rows = -(-samples // log_every)
    return int((fixed + rows * per_row) * (1.0 + TRANSIENT_FRACTION)) + LOADED_AFTER_CHECK


def _memory_parts(
    samples: int,
    n: int,
    m: int,
    n_m: int,
    p_m: int,
    controller_bytes: int,
    state_size: int | None,
    extra_columns: int,
) -> tuple[int, int]:
    """(bytes kept whatever the decimation, bytes per logged row), before the transient share."""
    reference = 8 * samples * (1 + p_m + n_m + m)
    per_row = 8 * ((4 * n if state_size is None else state_size) + 2 * n + 4 * m + 3
                   + extra_columns)  # fmt: skip
    return reference + int(controller_bytes), per_row


def check_memory(
    samples: int,
    log_every: int,
    n: int,
    m: int,
    n_m: int,
    p_m: int,
    dt: float,
    available: int | None = None,
    controller_bytes: int = 0,
    state_size: int | None = None,
    extra_columns: int = 0,
) -> int:
    """Refuse, before allocating, a run whose arrays would not fit in memory.

    The run's peak (:func:`run_memory`) on top of what the process already holds must stay
    within :data:`MEMORY_SHARE` of the machine's memory (:func:`memory_budget`). Returns
    the run's estimate in bytes.

    Parameters
    ----------
    samples, log_every : int
        Samples of the run and the log decimation.
    n, m, n_m, p_m : int
        Joints, outputs, ideal-model states and inputs.
    dt : float
        Sample period, s (for the longest duration that fits).
    available : int, optional
        Bytes available, for a check against a stated budget; by default the machine's
        physical memory less what the process holds now.
    controller_bytes : int, optional
        The controller's own logs (:meth:`fjmanip.Controller.log_bytes`).
    state_size, extra_columns : int, optional
        As in :func:`run_memory`.
    """
    sizes = (n, m, n_m, p_m)
    needed = run_memory(samples, log_every, *sizes, int(controller_bytes), state_size,
                        extra_columns)  # fmt: skip
    avail, held, budget = memory_budget(available)
    if needed <= budget:
        return needed
    base = run_memory(samples, samples, *sizes, int(controller_bytes), state_size, extra_columns)
    per_row = (1.0 + TRANSIENT_FRACTION) * _memory_parts(samples, *sizes, 0, state_size,
                                                          extra_columns)[1]  # fmt: skip
    if base < 0.95 * budget:  # decimating the rows can make it fit
        fit = int(np.ceil(samples * per_row / (budget - base)))
        hint = f"log_every >= {fit} keeps the logged rows within memory"
    else:
        hint = (
            "the reference (8 bytes x (1 + p_m + n_m + m) per sample) and the controller's "
            f"logs ({_bytes_text(int(controller_bytes))}) alone do not fit: shorten the run "
            "(--duration), raise dt (--dt) or the controller's log_every"
        )
    per_sample = needed / samples
    max_samples = max(0, int(budget / per_sample))
    raise MemoryLimitError(
        needed + held,
        avail,
        f"{hint}; at most about {max_samples} samples fit (a duration of {max_samples * dt:.4g} s "
        f"at dt = {dt:g} s, log_every = {log_every})",
    )


def _check_sizes(output: Output, ideal_model: IdealModel, trajectory: Trajectory) -> None:
    m = output.dim
    if ideal_model.m != m:
        raise DimensionError(
            "ideal model output C_m",
            f"m = {m} rows",
            f"{ideal_model.m} rows",
            "the ideal model must have as many outputs as the plant",
        )
    if ideal_model.p_m != 2 * trajectory.dim or trajectory.dim != m:
        raise DimensionError(
            "trajectory",
            f"dim = m = {m} (u_m = [x_rd; ẋ_rd] of size p_m = {ideal_model.p_m})",
            f"dim = {trajectory.dim}",
        )


def build_loop(
    plant: FlexibleJointPlant,
    controller: Controller | Callable[[float, Measurement], ArrayLike],
    *,
    output: Output,
    trajectory: Trajectory,
    ideal_model: IdealModel,
    duration: float,
    dt: float = 1e-3,
    q0: ArrayLike | None = None,
    dq0: ArrayLike | None = None,
    qm0: ArrayLike | None = None,
    dqm0: ArrayLike | None = None,
    x_m0: ArrayLike | None = None,
    substeps: int | str = "auto",
    backend: str = "auto",
    sensors: str | Sensors = "link",
    log_every: int = 1,
    divergence_limit: float = 1e6,
    notes: Mapping[str, Any] | None = None,
    events: Sequence[Event] = (),
) -> ClosedLoop:
    """Resolve and check every piece of a run, without simulating anything.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The arm.
    controller : Controller or callable
        A :class:`~fjmanip.controllers.Controller`, or any
        ``controller(t, measurement) -> tau`` returning shape (n,) N·m.
    output : Output
        The output y = α x + ẋ; it must be square (m = n).
    trajectory : Trajectory
        Commanded output positions, dimension m.
    ideal_model : IdealModel
        Eq. (7) with m outputs and p_m = 2m inputs [x_rd; ẋ_rd].
    duration : float
        Simulated time, s.
    dt : float, optional
        Sample period of control, logging and the ideal model, s (1 kHz by default);
        the controller's own ``sample_time`` must be an integer multiple of it.
    q0, dq0, qm0, dqm0 : array_like, optional
        Initial state, shape (n,) each. ``q0`` defaults to the inverse kinematics of
        the trajectory's start; ``qm0`` to ``q0`` (no spring deflection); rates to 0.
    x_m0 : array_like, optional
        Ideal-model initial state; [x_rd(0); ẋ_rd(0)] by default.
    substeps : int or "auto", optional
        Plant steps per sample (h = dt / substeps); ``"auto"`` (default) picks them
        from the plant's fastest linearised mode at the start (:func:`auto_substeps`;
        the rule and its numbers are in ``metadata["substeps_rule"]``).
    backend : str, optional
        The plant stepper (:func:`fjmanip.steppers.make_stepper`).
    sensors : str or Sensors, optional
        What the robot measures. ``"link"`` (default): the whole state, the output's
        angles from the link (x, ẋ and J from q, q̇); ``"motor"``: the whole state, the
        output evaluated at q_m, q̇_m (collocated encoders); the fast term (19) always
        uses q̇ − q̇_m. Or a :class:`~fjmanip.observers.Sensors` (or its string, e.g.
        ``"motor-encoders"``, ``"link-encoders+motor-encoders+differences"``;
        :meth:`~fjmanip.observers.Sensors.parse`): the controller then gets only what
        those sensors read, the rest from an observer started at rest at q0
        (:meth:`~fjmanip.observers.Sensors.wrap`; ``metadata["sensors"]``).
    log_every : int, optional
        Keep one sample in ``log_every`` in the result.
    divergence_limit : float, optional
        A state or torque entry beyond this magnitude counts as divergence, > 0.
    notes : mapping, optional
        Extra metadata carried into the result.
    events : sequence of Event, optional
        Timed off-nominal events (payload capture, stiffness degradation, torque
        saturation, measurement noise, encoder quantisation, computation delay).

    Raises
    ------
    DimensionError, WorkspaceError, ParameterError
        On inconsistent inputs.
    """
    if not isinstance(plant, FlexibleJointPlant):
        raise ParameterError("plant", plant, "a FlexibleJointPlant")
    link = plant.link
    output.check_square(link)  # binds a JointSpaceOutput to the robot, too
    _check_sizes(output, ideal_model, trajectory)
    for name, v in (("duration", duration), ("dt", dt)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(name, v, "finite and > 0")
    if not (divergence_limit > 0):
        raise ParameterError("divergence_limit", divergence_limit, "> 0")
    suite = _sensor_suite(sensors)
    ctrl = _as_controller(controller)
    samples = round(duration / dt)
    log_every = _positive_int("log_every", log_every)
    dims = LoopDimensions(plant.n, output.dim, ideal_model.n_m, ideal_model.p_m, dt, samples)
    check_workspace(link, output, trajectory, duration)
    xd0, vd0 = trajectory(0.0)
    if q0 is None:
        q0 = inverse_kinematics(link, output, xd0)
    z0 = plant.initial_state(q0, dq0, qm0, dqm0)
    notes = dict(notes or {})
    if suite is not None:
        ctrl = suite.wrap(ctrl, plant, output, z0[: plant.n])
        notes["sensors"] = suite.describe()
    geared = 2 * plant.n if np.any(plant.motor.gear_ratio != 1.0) else 0
    sensed = plant.n if getattr(ctrl, "measures_joint_torque", False) else 0
    check_memory(
        samples, log_every, plant.n, output.dim, ideal_model.n_m, ideal_model.p_m, dt,
        controller_bytes=ctrl.log_bytes(dims), state_size=plant.state_size,
        extra_columns=geared + sensed,
    )  # fmt: skip
    if substeps == "auto":
        substeps, notes["substeps_rule"] = auto_substeps(plant, z0, float(dt))
    elif isinstance(substeps, str):
        raise ParameterError("substeps", substeps, "a positive integer or 'auto'")
    assert not isinstance(substeps, str)
    xm = np.concatenate([xd0, vd0]) if x_m0 is None else as_vector("x_m0", x_m0, ideal_model.n_m)
    if xm.shape[0] != ideal_model.n_m:
        raise DimensionError(
            "x_m0",
            (ideal_model.n_m,),
            xm.shape,
            "give x_m0 explicitly for a non-default ideal model",
        )
    return ClosedLoop(
        plant=plant,
        controller=ctrl,
        output=output,
        ideal_model=ideal_model,
        discrete_ideal_model=ideal_model.discretize(dt),
        trajectory=trajectory,
        dt=float(dt),
        samples=int(samples),
        controller_hold=_hold(ctrl, dt),
        substeps=_positive_int("substeps", substeps),
        backend=backend,
        sensors=sensors if isinstance(sensors, str) and suite is None else "link",
        log_every=log_every,
        divergence_limit=float(divergence_limit),
        z0=z0,
        x_m0=xm,
        notes=notes,
        events=_events(events, plant),
    )


def _sensor_suite(sensors: str | Sensors) -> Sensors | None:
    """The sensor suite a ``sensors`` argument names; ``None`` for "link" and "motor"."""
    if isinstance(sensors, Sensors):
        return sensors
    if not isinstance(sensors, str):
        raise ParameterError("sensors", sensors, f"one of {SENSORS}, a Sensors or its string")
    return None if sensors in SENSORS else Sensors.parse(sensors)


def _events(events: Sequence[Event], plant: FlexibleJointPlant) -> tuple[Event, ...]:
    out = tuple(events)
    if out and plant.base.events_reason is not None:
        raise ParameterError("events", [type(e).__name__ for e in out], plant.base.events_reason)
    for e in out:
        if not isinstance(e, Event):
            raise ParameterError("events", e, "fjmanip.loop.events.Event instances")
    return out
