"""The closed loop: plant, output, ideal model, trajectory and controller.

Per control sample k (period dt, t_k = k dt):

1. measure the link side (q, q̇) and the motors (q_m, q̇_m);
2. evaluate the output x, ẋ, J_y and y = α x + ẋ (6);
3. command u_m = [x_rd(t_k); ẋ_rd(t_k)], ideal output y_m = C_m x_m (7b), e_y (8);
4. call the controller (every ``sample_time / dt`` samples; τ held in between);
5. integrate the plant over [t_k, t_k + dt] with τ held, by ``substeps`` RK4 steps;
6. advance the ideal model by its exact zero-order-hold discretisation.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ._checks import as_vector
from .controllers.base import CallableController, Controller, LoopDimensions, Measurement
from .errors import DimensionError, ParameterError, SimulationDiverged, WorkspaceError
from .ideal_model import IdealModel
from .integrators import make_stepper
from .kinematics import inverse_kinematics, reach
from .link_model import LinkModel, RobotSource, as_link_model
from .outputs import Output, TaskSpaceOutput
from .plant import FlexibleJointPlant
from .result import SimulationResult
from .trajectories import PolylineTrajectory, Trajectory

__all__ = ["simulate", "versions"]


def versions() -> dict[str, str]:
    """Versions of fjmanip and its main dependencies."""
    import importlib.metadata as md

    out = {"python": platform.python_version(), "pinocchio": pin.__version__}
    for pkg in ("fjmanip", "numpy", "scipy", "example-robot-data"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "unknown"
    return out


def _resolve_plant(plant: FlexibleJointPlant | str, link: LinkModel) -> FlexibleJointPlant:
    if isinstance(plant, FlexibleJointPlant):
        if plant.link is not link and plant.link.n != link.n:
            raise DimensionError("plant", (link.n,), (plant.n,), "plant and robot disagree")
        return plant
    if isinstance(plant, str):
        from .presets import plant_from_name

        return plant_from_name(plant, link)
    raise ParameterError("plant", plant, "a FlexibleJointPlant or a plant name")


def _as_controller(controller: Controller | Callable[..., Any]) -> Controller:
    if isinstance(controller, Controller):
        return controller
    if callable(controller):
        return CallableController(controller)
    raise ParameterError("controller", controller, "a Controller or callable(t, measurement)")


def _check_workspace(
    link: LinkModel, output: Output, trajectory: Trajectory, duration: float
) -> None:
    if not isinstance(output, TaskSpaceOutput):
        return
    pos = [i for i, c in enumerate(output.components) if c in ("x", "y", "z")]
    if not pos:
        return
    jp = np.asarray(link.model.jointPlacements[1].translation)  # first joint, in the world
    r = reach(link)
    times = np.linspace(0.0, duration, 1001)
    if isinstance(trajectory, PolylineTrajectory):
        times = np.concatenate(
            [times, trajectory.vertex_times[trajectory.vertex_times <= duration]]
        )
    rows = [("x", "y", "z").index(output.components[i]) for i in pos]
    X = trajectory.evaluate_many(times)[0][:, pos]
    dist = np.linalg.norm(X - jp[rows], axis=1)
    outside = np.flatnonzero(dist > r)
    if outside.size:
        i = int(outside[np.argmin(times[outside])])  # the earliest offending time
        raise WorkspaceError(
            np.round(X[i], 6).tolist(),
            f"its distance from the first joint, {dist[i]:.4f} m, exceeds the reach "
            f"{r:.4f} m of {link.name!r}",
            time=float(times[i]),
            reach=r,
        )


def simulate(
    robot: RobotSource | LinkModel,
    controller: Controller | Callable[[float, Measurement], ArrayLike],
    *,
    plant: FlexibleJointPlant | str = "nominal",
    trajectory: Trajectory | None = None,
    duration: float = 60.0,
    dt: float = 1e-3,
    q0: ArrayLike | None = None,
    dq0: ArrayLike | None = None,
    qm0: ArrayLike | None = None,
    dqm0: ArrayLike | None = None,
    output: Output | None = None,
    ideal_model: IdealModel | None = None,
    x_m0: ArrayLike | None = None,
    substeps: int = 1,
    backend: str = "auto",
    sensors: str = "link",
    profile: bool = False,
    log_every: int = 1,
    divergence_limit: float = 1e6,
    progress: Callable[[float, float], None] | None = None,
) -> SimulationResult:
    """Simulate a flexible-joint arm in closed loop.

    Parameters
    ----------
    robot : str, pathlib.Path, pinocchio.Model or LinkModel
        The arm: a URDF path, a bundled or ``example-robot-data`` name, a Pinocchio
        model or a loaded :class:`~fjmanip.link_model.LinkModel`.
    controller : Controller or callable
        A :class:`~fjmanip.controllers.Controller`, or any
        ``controller(t, measurement) -> tau`` returning shape (n,) N·m.
    plant : FlexibleJointPlant or str, optional
        A plant built on ``robot``, or one of the paper's ``"nominal"``, ``"soft"``,
        ``"nonlinear"`` (``"nonlinear:consistent"`` adds the rotor inertia to M),
        whose per-joint motor parameters are then applied to every joint.
    trajectory : Trajectory, optional
        Commanded output positions; the paper's square by default.
    duration : float, optional
        Simulated time, s.
    dt : float, optional
        Simulation sample period, s: control, logging and ideal-model rate (the
        controller's own ``sample_time`` must be an integer multiple of it).
    q0, dq0, qm0, dqm0 : array_like, optional
        Initial state, shape (n,) each. ``q0`` defaults to the inverse kinematics of
        the trajectory's start; ``qm0`` to ``q0`` (no spring deflection); rates to 0.
    output : Output, optional
        The output y = α x + ẋ; task-space (x, y) with α = 0.5 by default.
    ideal_model : IdealModel, optional
        Eq. (7); the paper's second-order model for m outputs with the output's α
        by default.
    x_m0 : array_like, optional
        Ideal-model initial state; [x_rd(0); ẋ_rd(0)] by default.
    substeps : int, optional
        RK4 steps per sample (h = dt / substeps). One is the default: on the paper's
        six cases at 1 kHz it stays within 2.2e-8 rad of four substeps over the whole
        run, far below the control effects measured (of order 1e-2 m).
    backend : {"auto", "native", "numpy"}, optional
        The plant stepper (:func:`fjmanip.integrators.make_stepper`): the compiled one
        when it was built and the plant's models are built in (``"auto"``), or either
        explicitly. Both integrate the same RK4 and agree to rounding; the one used is
        in ``result.metadata["backend"]``.
    sensors : {"link", "motor"}, optional
        Where the output's angles are measured: ``"link"`` (default, Sec. II.B and
        BENCHMARK.md: x_r, ẋ_r and J from q, q̇) or ``"motor"`` (collocated encoders:
        the output evaluated at q_m, q̇_m). The fast term (19) always uses q̇ − q̇_m.
    profile : bool, optional
        Record the wall time spent in each part of the loop (reference, output,
        controller, plant integration, logging and checks) in
        ``result.metadata["timing_s"]``. Adds about 1 µs per sample.
    log_every : int, optional
        Keep one sample in ``log_every`` in the result (decimated logging for long runs;
        the loop itself still runs at ``dt``). A controller's own logs have their own
        ``log_every``.
    divergence_limit : float, optional
        A state or torque entry beyond this magnitude counts as divergence.
    progress : callable, optional
        Called as ``progress(t, duration)`` about every simulated second.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationDiverged
        With the time, the quantity and the partial result in ``.result``.
    DimensionError, WorkspaceError, ParameterError
        On inconsistent inputs, before anything is simulated.
    """
    wall0 = time.perf_counter()
    link = as_link_model(robot)
    fjp = _resolve_plant(plant, link)
    link = fjp.link
    n = link.n
    if output is None:
        output = TaskSpaceOutput(("x", "y"), alpha=0.5)
    output.check_square(link)  # binds a JointSpaceOutput to the robot, too
    m = output.dim
    if ideal_model is None:
        from .presets import PAPER

        ideal_model = IdealModel.second_order(m, PAPER.omega_n, PAPER.zeta, output.alpha)
    if ideal_model.m != m:
        raise DimensionError(
            "ideal model output C_m",
            f"m = {m} rows",
            f"{ideal_model.m} rows",
            "the ideal model must have as many outputs as the plant",
        )
    if trajectory is None:
        from .presets import paper_trajectory

        trajectory = paper_trajectory()
    if ideal_model.p_m != 2 * trajectory.dim or trajectory.dim != m:
        raise DimensionError(
            "trajectory",
            f"dim = m = {m} (u_m = [x_rd; ẋ_rd] of size p_m = {ideal_model.p_m})",
            f"dim = {trajectory.dim}",
        )
    for name, v in (("duration", duration), ("dt", dt)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(name, v, "finite and > 0")
    if sensors not in ("link", "motor"):
        raise ParameterError("sensors", sensors, "'link' or 'motor'")
    motor_side = sensors == "motor"
    if int(log_every) != log_every or log_every < 1:
        raise ParameterError("log_every", log_every, "a positive integer")
    if int(substeps) != substeps or substeps < 1:
        raise ParameterError("substeps", substeps, "a positive integer")
    ctrl = _as_controller(controller)
    hold = 1
    if ctrl.sample_time is not None:
        ratio = ctrl.sample_time / dt
        hold = round(ratio)
        if hold < 1 or abs(ratio - hold) > 1e-9 * max(1.0, ratio):
            raise ParameterError(
                "controller.sample_time", ctrl.sample_time, f"an integer multiple of dt = {dt}"
            )
    N = round(duration / dt)
    _check_workspace(link, output, trajectory, duration)

    xd0, vd0 = trajectory(0.0)
    if q0 is None:
        q0 = inverse_kinematics(link, output, xd0)
    x = fjp.initial_state(q0, dq0, qm0, dqm0)
    disc = ideal_model.discretize(dt)
    xm = np.concatenate([xd0, vd0]) if x_m0 is None else as_vector("x_m0", x_m0, ideal_model.n_m)
    if xm.shape[0] != ideal_model.n_m:
        raise DimensionError(
            "x_m0",
            (ideal_model.n_m,),
            xm.shape,
            "give x_m0 explicitly for a non-default ideal model",
        )
    dims = LoopDimensions(n, m, ideal_model.n_m, ideal_model.p_m, dt * hold, -(-N // hold))
    ctrl.reset(dims)

    # The reference does not depend on the plant: command, ideal model and y_m first.
    clock = time.perf_counter
    t_ref0 = clock()
    t_all: NDArray[np.float64] = np.arange(N, dtype=float) * dt
    U = np.hstack(trajectory.evaluate_many(t_all))
    XM = disc.states(xm, U)
    YM = XM @ ideal_model.C.T
    timing = {
        "reference": clock() - t_ref0,
        "output": 0.0,
        "controller": 0.0,
        "plant": 0.0,
        "logging_and_checks": 0.0,
    }
    NL = -(-N // log_every)  # logged rows
    Z = np.zeros((NL, 4 * n))  # logged state rows in the stepper's order [q, qm, dq, dqm]
    TAU = np.zeros((NL, n))
    XP = np.zeros((NL, m))  # output position part
    XD = np.zeros((NL, m))  # and its rate
    EE = np.zeros((NL, 3))

    meta: dict[str, Any] = {
        "plant": fjp.describe(),
        "controller": ctrl.describe(),
        "output": output.describe(),
        "ideal_model": {"A_m": ideal_model.A, "B_m": ideal_model.B, "C_m": ideal_model.C},
        "trajectory": trajectory.describe(),
        "duration": duration,
        "dt": dt,
        "substeps": substeps,
        "controller_hold": hold,
        "log_every": log_every,
        "sensors": sensors,
        "integrator": "classical RK4, fixed step dt/substeps, zero-order hold on tau",
        "x0": x.copy(),
        "x_m0": XM[0].copy() if N else xm.copy(),
        "versions": versions(),
    }
    if profile:
        meta["timing_s"] = timing  # filled in place, so partial results carry it too
    alpha = output.alpha
    stepper = make_stepper(fjp, dt, substeps, backend)
    meta["backend"] = stepper.backend
    tau = np.zeros(n)
    next_report = 1.0

    def signals(k: int) -> dict[str, NDArray[np.float64]]:
        """The logged rows of the first k samples."""
        k = -(-k // log_every)
        xp, xd = XP[:k], XD[:k]
        y: NDArray[np.float64] = np.asarray(alpha * xp + xd, float)
        ref = slice(0, k * log_every, log_every)
        return {
            "t": t_all[ref],
            "q": Z[:k, :n],
            "dq": Z[:k, 2 * n : 3 * n],
            "qm": Z[:k, n : 2 * n],
            "dqm": Z[:k, 3 * n :],
            "tau": TAU[:k],
            "x": xp,
            "xdot": xd,
            "ee_position": EE[:k],
            "y": y,
            "y_m": YM[ref],
            "e_y": YM[ref] - y,
            "x_m": XM[ref],
            "u_m": U[ref],
        }

    def partial(k: int, t_fail: float) -> SimulationResult:
        meta["wall_time_s"] = time.perf_counter() - wall0
        return SimulationResult(signals(k), ctrl.log(), meta, "diverged", t_fail)

    z = stepper.to_z(x)
    names = ("q", "qm", "dq", "dqm")
    limit2 = divergence_limit * divergence_limit
    for k in range(N):
        t = k * dt
        q, qm, dq, dqm = z[:n], z[n : 2 * n], z[2 * n : 3 * n], z[3 * n :]
        c0 = clock() if profile else 0.0
        s = output.evaluate(link, qm, dqm) if motor_side else output.evaluate(link, q, dq)
        c1 = clock() if profile else 0.0
        logged = k % log_every == 0
        if logged:
            j = k // log_every
            Z[j] = z
            XP[j], XD[j] = s.x, s.xdot
            EE[j] = s.ee_position
        c2 = clock() if profile else 0.0
        if k % hold == 0:
            y = alpha * s.x + s.xdot
            ym = YM[k]
            meas = Measurement(
                t, q, dq, qm, dqm, s.x, s.xdot, s.jacobian, y, XM[k], U[k], ym, ym - y
            )
            tau = np.asarray(ctrl(t, meas), dtype=float)
            if tau.shape != (n,):
                raise DimensionError(
                    f"torque returned by controller {ctrl.name!r} at t = {t:.4f} s",
                    (n,),
                    tau.shape,
                )
        c3 = clock() if profile else 0.0
        if logged:
            TAU[j] = tau
        c4 = clock() if profile else 0.0
        z_next = stepper.step_z(z, tau)
        c5 = clock() if profile else 0.0
        # ‖τ‖² + ‖z‖² < L² implies every |entry| < L: one sufficient test per sample; only
        # when it fails (or on NaN) look closer, τ first (a bad τ is what made z bad)
        if not tau @ tau + z_next @ z_next < limit2:
            peak = np.abs(tau).max()
            if peak != peak:
                raise SimulationDiverged(t, "tau (controller output)", float(np.nan), partial(k, t))
            if peak > divergence_limit:
                raise SimulationDiverged(t, "tau", float(peak), partial(k + 1, t))
            bad = ~np.isfinite(z_next) | (np.abs(z_next) >= divergence_limit)
            if np.any(bad):
                i = int(np.flatnonzero(bad)[0])
                qname = names[i // n] + f"[{i % n}]"
                raise SimulationDiverged(t + dt, qname, float(z_next[i]), partial(k + 1, t + dt))
        z = z_next
        if profile:
            c6 = clock()
            timing["output"] += c1 - c0
            timing["controller"] += c3 - c2
            timing["plant"] += c5 - c4
            timing["logging_and_checks"] += (c2 - c1) + (c4 - c3) + (c6 - c5)
        if progress is not None and t + dt >= next_report:
            progress(t + dt, duration)
            next_report += 1.0
    meta["wall_time_s"] = time.perf_counter() - wall0
    return SimulationResult(signals(N), ctrl.log(), meta)
