"""From a friction log to each joint's segments: rates, the rigid-body torque, the load.

With ``tauf`` columns the friction torque is read as logged. With ``tauj`` (the raw
joint-torque reading) the arm's rigid-body torque τ_J = M(q) q̈ + C(q, q̇) q̇ + g(q)
(Pinocchio's RNEA on the ``--robot`` URDF, with gravity when ``--gravity``) is
subtracted: the link-side equation of the flexible-joint model (1) with the spring's
torque read by the sensor, so τ_f = τ_sensor − τ_J. That needs every joint of the arm
in the log (its q). q̇ is the logged rate where there is one, and q̈ is differentiated
from it as :mod:`~fjmanip.identify.friction.rates` says; computed rates lose each
segment's ends (:func:`~fjmanip.identify.friction.rates.edge_samples`). The same τ_J is
the load of the load-dependent term. With a robot but a ``tauf`` log, τ_J is formed when the log has
every joint (else no load term can be fitted, and the command says so).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ...errors import ParameterError
from ...robot.link_model import LinkModel
from .log import MIN_SEGMENT, FrictionLog
from .models import SegmentData
from .rates import edge_samples, segment_rates

__all__ = ["JointData", "prepare"]


@dataclass(frozen=True)
class JointData:
    """One log's data of every joint, segment by segment.

    Attributes
    ----------
    source : str
        The log's file.
    joints : dict
        Joint name → its segments.
    rates_logged : bool
        Whether q̇ was logged (else computed from q).
    gravity : dict
        Joint name → g_i(q) along its segments (a gravity-on copy of the arm), when the
        torque was not corrected for gravity and the arm is known; else empty.
    """

    source: str
    joints: dict[str, list[SegmentData]]
    rates_logged: bool
    gravity: dict[str, NDArray[np.float64]]


def _rigid(
    link: LinkModel, q: NDArray[np.float64], dq: NDArray[np.float64], ddq: NDArray[np.float64]
) -> NDArray[np.float64]:
    model, data = link.model, link.model.createData()
    return np.array([pin.rnea(model, data, a, b, c) for a, b, c in zip(q, dq, ddq, strict=True)])


def _arm_columns(log: FrictionLog, link: LinkModel) -> list[int] | None:
    """The log's column of each of the arm's joints, or None when one is missing."""
    try:
        return [log.joints.index(j) for j in link.joint_names]
    except ValueError:
        return None


def prepare(
    log: FrictionLog,
    cutoff: float,
    *,
    link: LinkModel | None = None,
    gravity_link: LinkModel | None = None,
    need_load: bool = False,
) -> JointData:
    """Each joint's segments of a log (module docstring).

    Parameters
    ----------
    log : FrictionLog
        The log.
    cutoff : float
        The derivative filter's cut-off, Hz.
    link : LinkModel, optional
        The arm, as the torque is corrected with (gravity on or off); required for a
        ``tauj`` log.
    gravity_link : LinkModel, optional
        The arm with gravity on, for the gravity check of a fit made without it.
    need_load : bool, optional
        Form the load τ_J (``--load``): refused when it cannot be.

    Raises
    ------
    ParameterError
        A ``tauj`` log without an arm, or an arm whose joints the log lacks; a load
        that cannot be formed.
    """
    cols = None if link is None else _arm_columns(log, link)
    if link is not None:
        unknown = [j for j in log.joints if j not in link.joint_names]
        if unknown:
            raise ParameterError(
                f"{log.source}: joints",
                unknown,
                f"joints of {link.name} ({', '.join(link.joint_names)}): "
                "check the column names or --column",
            )
    if log.tauj is not None:
        if link is None:
            raise ParameterError(
                f"{log.source}: tauj_ columns",
                "no --robot",
                "--robot ROBOT: the raw joint torque needs the arm's rigid-body "
                "model subtracted (or give tauf_ columns)",
            )
        if cols is None:
            lack = [j for j in link.joint_names if j not in log.joints]
            raise ParameterError(
                f"{log.source}: q_ columns",
                lack,
                "every joint of the arm, to form its rigid-body torque from a "
                "tauj_ log (or give tauf_ columns)",
            )
    if need_load and (link is None or cols is None):
        raise ParameterError(
            "--load",
            True,
            "the joints' rigid-body torque: --robot ROBOT "
            "and a log with q_ for every joint of the arm",
        )
    out: dict[str, list[SegmentData]] = {j: [] for j in log.joints}
    grav: dict[str, list[NDArray[np.float64]]] = {j: [] for j in log.joints}
    for seg in log.segments():
        sl = seg.slice
        rows: slice | NDArray[np.intp] = sl
        t, q = log.t[sl], log.q[sl]
        dq_c, ddq = segment_rates(log, seg, cutoff)
        dq = log.dq[sl] if log.dq is not None else dq_c
        if log.dq is not None:  # the acceleration from the logged rate
            ddq = np.column_stack([np.gradient(dq[:, j], t) for j in range(log.n)])
        else:  # the filter's ends are guesses: leave them out
            keep = edge_samples(t, cutoff)
            if np.count_nonzero(keep) < MIN_SEGMENT:
                continue
            t, q, dq, ddq = t[keep], q[keep], dq[keep], ddq[keep]
            rows = np.arange(seg.start, seg.stop)[keep]
        load = None
        if link is not None and cols is not None:
            load = _rigid(link, q[:, cols], dq[:, cols], ddq[:, cols])
        if log.tauj is not None:
            assert load is not None and cols is not None
            y = log.tauj[rows] - load[:, [cols.index(j) for j in range(log.n)]]
        else:
            assert log.tauf is not None
            y = log.tauf[rows]
        g = None
        if gravity_link is not None and cols is not None:
            g = np.array([gravity_link.gravity_torque(x) for x in q[:, cols]])
        for j, name in enumerate(log.joints):
            lj = None if load is None or cols is None else load[:, cols.index(j)]
            out[name].append(SegmentData(t, q[:, j].copy(), dq[:, j].copy(), y[:, j].copy(), lj))
            if g is not None and cols is not None:
                grav[name].append(g[:, cols.index(j)])
    gravity = {k: np.concatenate(v) for k, v in grav.items() if v}
    return JointData(log.source, out, log.dq is not None, gravity)
