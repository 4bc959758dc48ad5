"""A demo that fits any arm: a start configuration and a smooth path around it.

* **Joint space**: every joint leaves its start (the neutral configuration moved 10 % of
  its range inside its URDF limits) by a few tenths of a radian (``joint_amplitude``,
  0.3 rad; 5 cm for a prismatic joint) toward the side with more room, and comes back.
* **Task space**: the start is the best-conditioned of a deterministic set of candidate
  configurations near the neutral one, each 10 % of every joint range inside its limits
  (largest smallest singular value of the output Jacobian, position rows scaled by the
  arm's reach); each position component moves by ``workspace_share`` of the reach (8 %)
  and each angle by ``angle_amplitude`` (0.2 rad).

Either way the excursions are halved (down to 1/8) until the whole path is reachable by
inverse kinematics, keeps every joint 5 % of its range clear of its limits, and — given
the plant — stays where the decoupled axes of the design hold
(:mod:`fjmanip.design.decoupled`); otherwise :class:`~fjmanip.errors.PathError` says why
and what to change. The shape is :class:`~fjmanip.loop.HarmonicTrajectory`: at rest at
the start, a closed figure repeating every ``period``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import PathError, WorkspaceError
from ..loop.trajectories import HarmonicTrajectory
from ..outputs.base import Output
from ..outputs.joint_space import JointSpaceOutput
from ..outputs.kinematics import inverse_kinematics
from ..plant.base import FlexibleJointPlant
from ..robot.link_model import LinkModel, reach
from .decoupled import decoupling, mobility_spread, path_configurations
from .gains import coupled_errors, predicted_errors

__all__ = [
    "DEMO_PERIOD",
    "DEMO_PERIODS",
    "demo_trajectory",
    "fitted_demo",
    "joint_limits",
    "start_configuration",
]

#: Period of the demo figure, s.
DEMO_PERIOD = 8.0
#: Periods :func:`fitted_demo` tries, shortest first, s.
DEMO_PERIODS = (8.0, 12.0, 16.0, 24.0, 32.0, 48.0, 64.0, 96.0, 128.0)
#: The demo keeps this share of each finite joint range clear of both limits.
LIMIT_MARGIN = 0.1
#: Candidate start configurations tried in task space (the first is the joint-space one).
_CANDIDATES = 64


def joint_limits(link: LinkModel) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lower and upper position limits, shape (n,) each; ±inf where the URDF gives none.

    :meth:`fjmanip.robot.LinkModel.position_limits`.
    """
    return link.position_limits()


def _inner_limits(
    link: LinkModel, share: float = LIMIT_MARGIN
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The limits moved ``share`` of each finite range inwards (±inf where none)."""
    lo, hi = joint_limits(link)
    margin = np.where(np.isfinite(hi - lo), share * (hi - lo), 0.0)
    return lo + margin, hi - margin


def _joint_start(link: LinkModel) -> NDArray[np.float64]:
    lo, hi = _inner_limits(link)
    return np.clip(link.neutral(), lo, hi)


def _scaled_jacobian(link: LinkModel, output: Output, q: NDArray[np.float64]) -> float:
    J = output.evaluate(link, q, np.zeros(link.n)).jacobian.copy()
    labels = output.labels
    r = max(reach(link), 1e-3)
    for i, lab in enumerate(labels):
        if lab.endswith("(m)"):
            J[i] /= r
    return float(np.linalg.svd(J, compute_uv=False).min())


def start_configuration(link: LinkModel, output: Output) -> NDArray[np.float64]:
    """The demo's start configuration, shape (n,), rad (m for prismatic joints).

    Parameters
    ----------
    link : LinkModel
        The arm.
    output : Output
        The output; in joint space the start is the neutral configuration moved 10 % of
        each finite range inside its limits, in task space the best-conditioned candidate
        (module docstring).
    """
    q_js = _joint_start(link)
    if isinstance(output, JointSpaceOutput):
        return q_js
    lo, hi = _inner_limits(link)
    rng = np.random.default_rng(0)
    candidates = [q_js] + [
        np.clip(q_js + rng.uniform(-1.0, 1.0, link.n), lo, hi) for _ in range(_CANDIDATES - 1)
    ]
    scores = [_scaled_jacobian(link, output, q) for q in candidates]
    best = int(np.argmax(scores))
    if scores[best] < 1e-9:
        raise PathError(
            np.round(output.position(link, candidates[best]), 4).tolist(),
            f"the output {output.labels} is singular at every start tried on {link.name!r} "
            f"({len(candidates)} configurations): the kept joints cannot move every component "
            "(e.g. a roll about the end effector's own axis). Choose other joints (--keep, "
            "--lock or --chain), another --end-effector or --output joint",
        )
    return np.asarray(candidates[best], float)


def _joint_amplitudes(
    link: LinkModel, q0: NDArray[np.float64], angle: float, length: float
) -> NDArray[np.float64]:
    lo, hi = joint_limits(link)
    up, down = hi - q0, q0 - lo
    size = np.where(np.array(link.joint_types) == "prismatic", length, angle)
    room = 0.8 * np.maximum(up, down)
    sign = np.where(up >= down, 1.0, -1.0)
    return sign * np.minimum(size, room)


def _path_problem(
    link: LinkModel,
    output: Output,
    traj: HarmonicTrajectory,
    q0: NDArray[np.float64],
    plant: FlexibleJointPlant | None,
    band: float,
) -> str | None:
    """Why the path will not do (out of reach, past the limits, near a singularity), or None.

    Along 41 samples of a period: the inverse kinematics must converge, every joint must
    keep half of :data:`LIMIT_MARGIN` of its range clear of its limits, and (with a
    plant) the decoupled mobility must stay within [1/band, band]
    (:func:`~fjmanip.design.decoupled.mobility_spread`).
    """
    points = traj.sample(np.linspace(0.0, traj.period, 41))
    if isinstance(output, JointSpaceOutput):
        configs = [np.asarray(p, float) for p in points]
    else:
        q, configs = q0.copy(), []
        for x in points:
            try:
                q = inverse_kinematics(link, output, x, q, tol=1e-9)
            except WorkspaceError:
                return "out of reach"
            configs.append(q.copy())
    lo, hi = _inner_limits(link, 0.5 * LIMIT_MARGIN)
    Q = np.array(configs)
    past = np.flatnonzero(np.any((Q < lo - 1e-12) | (Q > hi + 1e-12), axis=0))
    if past.size:
        names = ", ".join(link.joint_names[j] for j in past)
        return f"past the joint limits (less {50 * LIMIT_MARGIN:g} % of the range) of {names}"
    if plant is not None:
        T = decoupling(plant, output, configs)
        lo_m, hi_m = mobility_spread(plant, output, T, configs)
        if not (1.0 / band <= lo_m and hi_m <= band):
            return (
                f"near a singularity of this output (the decoupled mobility ranges over "
                f"[{lo_m:.3g}, {hi_m:.3g}], band [{1 / band:.3g}, {band:.3g}])"
            )
    return None


def demo_trajectory(
    link: LinkModel,
    output: Output,
    q0: ArrayLike,
    *,
    period: float = DEMO_PERIOD,
    joint_amplitude: float = 0.3,
    prismatic_amplitude: float = 0.05,
    workspace_share: float = 0.08,
    angle_amplitude: float = 0.2,
    plant: FlexibleJointPlant | None = None,
    mobility_band: float = 2.0,
) -> HarmonicTrajectory:
    """A smooth path around the output at ``q0`` that fits the arm (module docstring).

    The excursions are halved (down to 1/8) until the path is reachable, keeps every
    joint clear of its limits and, with ``plant``, stays where the decoupled axes hold.

    Parameters
    ----------
    link : LinkModel
        The arm.
    output : Output
        Joint-space or task-space output.
    q0 : array_like
        The start configuration, shape (n,); the path starts at the output there.
    period : float, optional
        Period of the figure, s.
    joint_amplitude, prismatic_amplitude : float, optional
        Excursion of a revolute (rad) or prismatic (m) joint in joint space, capped at 80 %
        of the room to its farther limit.
    workspace_share : float, optional
        Excursion of a task-space position component as a share of the arm's reach.
    angle_amplitude : float, optional
        Excursion of a task-space angle component, rad.
    plant : FlexibleJointPlant, optional
        The nominal plant: the decoupled mobility must stay within ``mobility_band``
        along the path (:mod:`fjmanip.design.decoupled`).
    mobility_band : float, optional
        See :class:`~fjmanip.design.DesignRules`.

    Raises
    ------
    PathError
        If no path down to 1/8 of the size will do; the message says why and what to
        change.
    """
    qv = as_vector("q0", q0, link.n)
    x0 = output.position(link, qv)
    r = reach(link)
    if isinstance(output, JointSpaceOutput):
        amp = _joint_amplitudes(link, qv, joint_amplitude, prismatic_amplitude)
    else:
        amp = np.array(
            [workspace_share * r if lab.endswith("(m)") else angle_amplitude
             for lab in output.labels]
        )  # fmt: skip
    why = None
    for _ in range(4):
        traj = HarmonicTrajectory(x0, amp, period)
        why = _path_problem(link, output, traj, qv, plant, mobility_band)
        if why is None:
            return traj
        amp = 0.5 * amp
    raise PathError(
        np.round(x0, 4).tolist(),
        f"no demo path around this start is usable on {link.name!r}: down to excursions of "
        f"{np.round(2 * amp, 4).tolist()} it is {why}. Choose other joints (--keep, --lock "
        "or --chain), another --end-effector or --output joint, or give a --trajectory",
        reach=r,
    )


def fitted_demo(
    link: LinkModel,
    output: Output,
    q0: ArrayLike,
    kappa: float,
    *,
    share: float = 0.015,
    coupled_share: float = 0.04,
    periods: tuple[float, ...] = DEMO_PERIODS,
    plant: FlexibleJointPlant | None = None,
    mobility_band: float = 2.0,
) -> HarmonicTrajectory:
    """The demo path at the shortest period the arm's slow loop can follow closely.

    The slow loop of bandwidth κ (:func:`~fjmanip.design.gains.slow_loop`) lags a path
    by about ẍ / (κ α) (:func:`~fjmanip.design.gains.predicted_errors`): the demo takes
    the first of ``periods`` whose predicted RMS error is at most ``share`` of every
    component's travel over 1.5 periods — and, given the plant, whose prediction with the
    decoupled axes' residual coupling is at most ``coupled_share`` — or the longest.

    Parameters
    ----------
    link, output : LinkModel, Output
        The arm and its output.
    q0 : array_like
        The start configuration, shape (n,).
    kappa : float
        The slow-loop bandwidth, 1/s.
    share : float, optional
        Predicted RMS error as a share of the travel, at most.
    coupled_share : float, optional
        With ``plant``: the prediction with the decoupled axes' residual coupling along
        the path (:func:`~fjmanip.design.gains.coupled_errors`, against each component's
        travel floored by its unit group) at most this share (the design's verification
        target): a light axis moved by the heavy ones is not given a path it cannot hold.
    periods : tuple of float, optional
        Candidate periods, s.
    plant : FlexibleJointPlant, optional
        The nominal plant (:func:`demo_trajectory`).
    mobility_band : float, optional
        See :class:`~fjmanip.design.DesignRules`.
    """
    shape = demo_trajectory(
        link, output, q0, period=periods[0], plant=plant, mobility_band=mobility_band
    )
    configs = (
        []
        if plant is None
        else path_configurations(plant, output, shape, as_vector("q0", q0, link.n), shape.period)
    )
    traj = shape
    for T in periods:
        traj = HarmonicTrajectory(shape.center, shape.amplitude, T, shape.harmonics)
        pred = predicted_errors(traj, kappa, output.alpha, 1.5 * T)["e_x_rms_share"]
        if not np.all(pred[traj.travel > 0] <= share):
            continue
        if plant is None:  # no plant: no coupling to judge
            break
        both = coupled_errors(plant, output, traj, configs, kappa, 1.5 * T)["e_x_rms_share"]
        if np.all(both <= coupled_share):
            break
    return traj
