"""The compiled engine: the whole closed loop in C++ (``fjmanip/steppers/_native/loop.hpp``).

For the built-in pieces — the plants the compiled stepper covers (every coupling mode,
stiffness and friction model of :data:`fjmanip.steppers.native.NATIVE_PLANTS` and its
tables) and the free-floating plant (coupling ``none`` or ``rotor_bodies``, stepped by the
compiled RKMK4 of ``floating.hpp``, the method of
:class:`~fjmanip.steppers.LieRK4Stepper`; outputs through the generalised Jacobian J* on
the plant's free-flyer tree, for DSAC, DMSAC and the fixed-gain composite), joint-space
and task-space outputs (x, y, z and the SO(3) log with its exact rate, through
Pinocchio's frame kinematics in C++), DSAC, DMSAC, the baselines (the
fixed-gain and model-based composites, the motor PD with gravity and its inverse
kinematics), exact feedback linearisation (static, and dynamic on the coupled model),
joint-torque feedback with passivity-based
control (joint space and Cartesian impedance), and gravity compensation of any of them,
behind a state observer or the encoders' differences (:mod:`.compiled_observer`) —
the loop runs sample by sample in compiled code, writing straight into the result's
preallocated arrays and the controller's own logs, with the same divergence check and
partial result as :class:`~fjmanip.loop.engine.PythonEngine`, and computes the same
trajectory (to rounding). The C++ runs with the GIL released, so loops run in parallel on threads
(:func:`fjmanip.loop.many.run_loops`).

The boundary is typed (``fjmanip.steppers._core``, nanobind): the loop's sizes and
switches travel as a :class:`LoopConfig` of named fields, each array is checked for
dtype, contiguity and the shape those sizes give it (a wrong one is a
:class:`~fjmanip.errors.DimensionError`), each law hands its parameters to its own setter
(``set_adaptive``, ``set_fixed``, ``set_model_based``, ``set_motor_pd``,
``set_feedback_linearization``, ``set_torque_feedback``) from its typed
spec (:mod:`fjmanip.controllers.compiled_law`), and the compiled objects keep every
array they use alive.

Off-nominal events run compiled too (:mod:`.compiled_events`: the measurement and actuator
events in the loop, the plant events between chunks). Anything else — a user's callable or
controller, a user-defined model, ``backend="numpy"`` — runs on the Python engine;
:func:`compiled_unsupported_reason` says why, and ``run_loop(engine="auto")`` records it
in ``metadata["engine_reason"]``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .._checks import c_float64 as _c
from ..controllers.baselines import (
    FixedGainComposite,
    GravityCompensation,
    ModelBasedComposite,
    MotorPDGravity,
)
from ..controllers.compiled_law import CompiledLaw
from ..controllers.composite import DMSAC, DSAC
from ..controllers.dynamic_feedback import DynamicFeedbackLinearization
from ..controllers.feedback_linearization import FeedbackLinearization
from ..controllers.manifold_correction import CorrectedComposite
from ..controllers.torque_feedback import TorqueFeedbackImpedance, TorqueFeedbackPBC
from ..errors import ControllerError, ParameterError, SimulationDiverged
from ..outputs.joint_space import JointSpaceOutput
from ..outputs.task_space import TaskSpaceOutput
from ..plant.floating import FreeFloatingPlant
from ..plant.mount import Base, FixedBase, FreeFloatingBase
from ..result.result import SimulationResult
from ..robot.link_model import LinkModel
from ..robot.tree import find_frame
from ..steppers.native import (
    NativeStepper,
    drive_unsupported_reason,
    native_floating_plant,
    native_module,
    native_tree,
    native_unsupported_reason,
)
from .closed_loop import ClosedLoop
from .compiled_events import events_unsupported_reason, install_events, plant_event_samples
from .compiled_observer import (
    install_observer,
    observer_unsupported_reason,
    restore_observer,
    split_observed,
)
from .divergence import state_entry
from .engine_base import Engine, Progress
from .events import EventRunner
from .limits import warn_on_joint_limits
from .recorder import Recorder
from .singularity import warn_on_singularities

__all__ = ["COMPILED_CONTROLLERS", "CompiledEngine", "compiled_unsupported_reason"]

#: Controller classes the compiled loop implements (exact types: a subclass may change
#: the law); :class:`GravityCompensation` of any of them, too.
COMPILED_CONTROLLERS: tuple[type, ...] = (
    DSAC,
    DMSAC,
    FixedGainComposite,
    ModelBasedComposite,
    MotorPDGravity,
    FeedbackLinearization,
    DynamicFeedbackLinearization,
    TorqueFeedbackPBC,
    TorqueFeedbackImpedance,
    CorrectedComposite,
)
_CHUNK_S = 1.0  # progress is reported (and Ctrl-C seen) about every simulated second


def _same_link(a: LinkModel, b: LinkModel) -> bool:
    return a is b or (a.model == b.model and np.array_equal(a.gravity, b.gravity))


def compiled_unsupported_reason(loop: ClosedLoop) -> str | None:
    """Why the compiled engine cannot run ``loop`` (``None`` when it can).

    Parameters
    ----------
    loop : ClosedLoop
        The loop.
    """
    if native_module() is None:
        return "the compiled extension was not built with this installation"
    reason = events_unsupported_reason(loop)
    if reason is not None:
        return reason
    if loop.backend == "numpy":
        return "backend='numpy' asks for the NumPy stepper"
    ctrl, stages = split_observed(loop.controller)
    if stages:
        reason = observer_unsupported_reason(loop, ctrl, stages)
        if reason is not None:
            return reason
    reason = _BASES[type(loop.plant.base)][0](loop)
    if reason is not None:
        return reason
    inner = ctrl.inner if type(ctrl) is GravityCompensation else ctrl
    modelled: list[tuple[str, Any]] = []  # laws with a model and an output of their own
    if type(inner) is CorrectedComposite:  # the correction, then the law it wraps
        if type(ctrl) is GravityCompensation:
            return ("gravity compensation outside the manifold correction (put it inside: "
                    "CorrectedComposite(GravityCompensation(law), ...))")  # fmt: skip
        modelled.append(("a manifold correction", inner))
        ctrl = inner.law
        inner = ctrl.inner if type(ctrl) is GravityCompensation else ctrl
    if type(inner) not in COMPILED_CONTROLLERS:
        return f"controller {type(inner).__name__} is not built in (a Python law)"
    if type(ctrl) is GravityCompensation and not _same_link(ctrl.plant.link, loop.plant.link):
        return "gravity compensation from a link model other than the plant's"
    if isinstance(
        inner,
        ModelBasedComposite
        | MotorPDGravity
        | FeedbackLinearization
        | DynamicFeedbackLinearization
        | TorqueFeedbackPBC,
    ):
        modelled.append(("a baseline", inner))
    for what, law in modelled:
        if law.output is not loop.output and law.output.describe() != loop.output.describe():
            return f"{what} whose output differs from the loop's"
        if law.plant.link.n != loop.plant.link.n:
            return f"{what} on a model of another size"
    if type(loop.output) not in (JointSpaceOutput, TaskSpaceOutput):
        return f"output {type(loop.output).__name__} is not built in"
    return None


def _floating_reason(loop: ClosedLoop) -> str | None:
    """Why the compiled loop cannot run a free-floating plant (``None`` when it can)."""
    plant = loop.plant
    if not isinstance(plant, FreeFloatingPlant):
        return f"plant class {type(plant).__name__} is not built in"
    if loop.backend not in ("auto", "lie"):
        return f"backend {loop.backend!r} on a free-floating base (the compiled RKMK4 is 'lie')"
    reason = drive_unsupported_reason(plant)
    if reason is not None:
        return reason
    if type(loop.controller) not in (DSAC, DMSAC, FixedGainComposite):
        return (
            f"controller {type(loop.controller).__name__} on a free-floating base (the "
            "compiled loop runs DSAC, DMSAC and the fixed-gain composite there)"
        )
    return None


def _fixed_reason(loop: ClosedLoop) -> str | None:
    """Why the compiled loop cannot run a fixed-base plant (``None`` when it can)."""
    return native_unsupported_reason(loop.plant)


def _frame(loop: ClosedLoop, link: LinkModel | None = None) -> tuple[int, NDArray[np.float64]]:
    """Parent joint and placement (rotation row-major 9, translation 3) of the output frame."""
    link = loop.plant.link if link is None else link
    name = getattr(loop.output, "frame", None) or link.end_effector
    return _placement(link.model.frames[link.frame_id(name)])


def _placement(frame: Any) -> tuple[int, NDArray[np.float64]]:
    """A Pinocchio frame's parent joint and placement (rotation row-major 9, translation 3)."""
    M = frame.placement
    return int(frame.parentJoint), np.concatenate([np.ravel(M.rotation), M.translation])


def _kinematics(lib: Any, loop: ClosedLoop, link: LinkModel) -> Any:
    """The compiled kinematics (``_core.Kinematics``) of ``link`` with the output's frame."""
    parent, placement = _frame(loop, link)
    return lib.kinematics(native_tree(link.model), parent, _c(placement))


class _Parts(NamedTuple):
    """The compiled plant of a loop and what the loop evaluates its output on."""

    plant: Any  # _core.Plant or _core.FloatPlant
    kinematics: Any  # _core.Kinematics with the output's frame
    backend: str  # the stepper it amounts to


def _fixed_parts(lib: Any, loop: ClosedLoop) -> _Parts:
    """The compiled RK4 plant and the arm's kinematics with the output's frame."""
    handle = NativeStepper(loop.plant, loop.dt, loop.substeps).handle
    return _Parts(handle, _kinematics(lib, loop, loop.plant.link), "native")


def _floating_parts(lib: Any, loop: ClosedLoop) -> _Parts:
    """The compiled free-floating plant (RKMK4) and its tree's kinematics with the frame."""
    plant = loop.plant
    assert isinstance(plant, FreeFloatingPlant)
    model = plant.solver_model()
    compiled_tree = native_tree(model)
    handle = native_floating_plant(plant, loop.dt, loop.substeps, compiled_tree)
    name = getattr(loop.output, "frame", None) or plant.link.end_effector
    parent, placement = _placement(model.frames[find_frame(model, name)])
    return _Parts(handle, lib.kinematics(compiled_tree, parent, _c(placement)), "lie")


#: Per kind of base: why the compiled loop cannot run it, and its compiled parts.
_BASES: dict[type[Base], tuple[Callable[[ClosedLoop], str | None], Callable[..., _Parts]]] = {
    FixedBase: (_fixed_reason, _fixed_parts),
    FreeFloatingBase: (_floating_reason, _floating_parts),
}


def _sensed_torques(loop: ClosedLoop, rec: Recorder, samples: int) -> None:
    """The joint-torque readings a torque-sensing law got, logged as the Python engine does.

    Without measurement events (which run on the Python engine with such a law) the reading
    is the transmission torque of the state at each control sample, by the plant in effect
    there; logged rows that are not control samples stay NaN.
    """
    every, hold = loop.log_every, loop.controller_hold
    rows = -(-samples // every)
    sensed = np.full((rec.z.shape[0], loop.n), np.nan)
    at = [j for j in range(rows) if (j * every) % hold == 0]
    if at:
        sensed[at] = rec.transmission_torques(np.asarray(at))  # the plant in effect at each
    rec.torque_measured = sensed


class CompiledEngine(Engine):
    """The closed loop in compiled code; see the module docstring."""

    name = "compiled"

    @classmethod
    def unsupported_reason(cls, loop: ClosedLoop) -> str | None:
        """:func:`compiled_unsupported_reason`.

        Parameters
        ----------
        loop : ClosedLoop
            The loop.
        """
        return compiled_unsupported_reason(loop)

    def run(
        self, loop: ClosedLoop, *, profile: bool = False, progress: Progress | None = None
    ) -> SimulationResult:
        """Run the loop; see :meth:`Engine.run`.

        Parameters
        ----------
        loop : ClosedLoop
            The loop.
        profile : bool, optional
            Record the wall time of the reference and of the compiled loop in
            ``metadata["timing_s"]``.
        progress : callable, optional
            Called as ``progress(t, duration)`` about every simulated second.
        """
        reason = compiled_unsupported_reason(loop)
        if reason is not None:
            raise ParameterError(
                "engine", self.name, f"an engine that can run this loop ({reason})"
            )
        lib = native_module()
        assert lib is not None
        wall0 = time.perf_counter()
        ctrl = loop.controller
        ctrl.reset(loop.dimensions())
        inner, stages = split_observed(ctrl)
        law: CompiledLaw = inner.compiled_law()  # type: ignore[attr-defined]
        reference = loop.reference()
        t_ref = time.perf_counter() - wall0
        n, N, m = loop.n, loop.samples, loop.output.dim
        plant = loop.plant
        rec = Recorder(n, m, N, loop.log_every, loop.output.alpha, reference, plant)
        link = plant.link
        parts = _BASES[type(plant.base)][1](lib, loop)
        meta: dict[str, Any] = {**loop.describe(), "backend": parts.backend, "engine": self.name}
        handle = self._create(lib, loop, law, parts.plant, parts.kinematics, reference, rec)
        law.install(handle, lambda nominal: _kinematics(lib, loop, nominal))
        if law.correction is not None:
            law.correction.install(handle, lambda nominal: _kinematics(lib, loop, nominal))
        if stages:
            install_observer(handle, loop, stages, lambda link: _kinematics(lib, loop, link))
        runner = None
        if loop.events:
            install_events(handle, loop)
            runner = EventRunner(loop.events, n, loop.dt, gear_ratio=plant.motor.gear_ratio)
            meta["event_log"] = runner.log  # filled in place, partial results carry it
        status = self._advance(handle, loop, rec, runner, progress)
        failure = handle.error if status == 2 else ""
        state = handle.state()
        law.restore(inner, state)
        if law.correction is not None:
            inner.native_restore_rate(state["manifold_rate"])  # type: ignore[attr-defined]
        if stages:
            restore_observer(stages, state)
        if getattr(ctrl, "measures_joint_torque", False):
            _sensed_torques(loop, rec, N if status == 0 else state["div_samples"])

        def logged(i: int) -> Any:  # what the output saw at logged sample i
            return plant.kinematics(rec.z[i])

        if status == 0:
            result = rec.result(N, ctrl.log(), meta)  # meta is filled in below, in place
            jac = self._jacobians(handle, loop, rec)
            warn_on_singularities(loop.output, link, result, jacobians=jac, kinematics=logged)
        meta["wall_time_s"] = time.perf_counter() - wall0
        if profile:
            meta["timing_s"] = {"reference": t_ref, "compiled_loop": meta["wall_time_s"] - t_ref}
        if status == 2:  # the law failed (e.g. its inverse kinematics): as the Python engine
            t = state["div_time"]
            partial = rec.result(state["div_samples"], ctrl.log(), meta, status="failed")
            raise ControllerError(t, ctrl.name, failure, partial)
        if status == 1:
            kind, i = state["div_kind"], state["div_index"]
            quantity = {1: "tau (controller output)", 2: "tau"}.get(
                kind, state_entry(i, n, loop.plant.state_parts) if i >= 0 else "state"
            )
            partial = rec.result(state["div_samples"], ctrl.log(), meta, state["div_time"])
            warn_on_singularities(loop.output, link, partial, kinematics=logged)  # often the why
            raise SimulationDiverged(state["div_time"], quantity, state["div_value"], partial)
        warn_on_joint_limits(link, result)
        return result

    @staticmethod
    def _advance(
        handle: Any,
        loop: ClosedLoop,
        rec: Recorder,
        runner: EventRunner | None,
        progress: Progress | None,
    ) -> int:
        """Run the loop in chunks, changing its plant where a plant event does.

        Returns the compiled loop's status: 0 done, 1 diverged, 2 the law failed.
        """
        N, dt = loop.samples, loop.dt
        chunk = max(1, round(_CHUNK_S / dt))
        stops = iter(plant_event_samples(loop).tolist() if runner is not None else ())
        stop, plant = next(stops, N), loop.plant
        status, k, report = 0, 0, chunk
        while k < N and status == 0:
            if k == stop:  # the runner decides, as in the Python engine, from this sample on
                assert runner is not None
                new = runner.plant_at(k, k * dt, plant)
                if new is not None:
                    plant = new
                    handle.set_plant(NativeStepper(new, dt, loop.substeps).handle)
                    rec.plant_changed(k, new)
                stop = next(stops, N)
            k = min(N, report, stop)
            status = handle.advance(k)
            if k == report or k == N:
                if status == 0 and progress is not None:
                    progress(k * dt, loop.duration)
                report = k + chunk
        return status

    @staticmethod
    def _create(
        lib: Any,
        loop: ClosedLoop,
        law: CompiledLaw,
        plant: Any,
        kin: Any,
        reference: tuple[NDArray[np.float64], ...],
        rec: Recorder,
    ) -> Any:
        """The compiled loop (``_core.Loop``), writing into the recorder's arrays."""
        n, m = loop.n, loop.output.dim
        im = loop.ideal_model
        out = loop.output
        rows = np.arange(m, dtype=np.int32)
        rref = _c(np.eye(3))
        if isinstance(out, TaskSpaceOutput):
            rows, rref = np.asarray(out.rows, dtype=np.int32), _c(out.reference_rotation)
        task = isinstance(out, TaskSpaceOutput)
        cfg = lib.LoopConfig()
        cfg.n, cfg.m, cfg.n_m, cfg.p_m = n, m, im.n_m, im.p_m
        cfg.samples, cfg.hold, cfg.log_every = loop.samples, loop.controller_hold, loop.log_every
        cfg.law_log_every = law.log_every
        cfg.task_space, cfg.motor_side = task, loop.sensors == "motor"
        cfg.gravity, cfg.has_rotation = law.gravity is not None, bool(task and np.any(rows >= 3))
        cfg.law, cfg.blocks = law.code, law.blocks
        cfg.dt, cfg.alpha, cfg.divergence_limit = loop.dt, out.alpha, loop.divergence_limit
        _, U, XM, YM = (_c(a) for a in reference)
        return lib.loop(
            plant, kin, cfg, rows=rows, reference_rotation=rref, kv=_c(law.kv),
            z0=_c(loop.z0), u_m=U, x_m=XM, y_m=YM, z_log=rec.z, tau_log=rec.tau, x_log=rec.x,
            xdot_log=rec.xdot, ee_log=rec.ee,
        )  # fmt: skip

    @staticmethod
    def _jacobians(handle: Any, loop: ClosedLoop, rec: Recorder) -> Any:
        """J_y at logged samples through the compiled output (task space), or None."""
        if not isinstance(loop.output, TaskSpaceOutput):
            return None

        def jac(idx: NDArray[np.intp]) -> NDArray[np.float64]:
            return np.asarray(handle.state_jacobians(_c(rec.z[idx])))

        return jac
