"""A warning, with the time and the joint, when a run leaves a joint's position limits."""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import JointLimitWarning
from ..result.result import SimulationResult
from ..robot.link_model import LinkModel

__all__ = ["warn_on_joint_limits"]


def warn_on_joint_limits(link: LinkModel, result: SimulationResult) -> None:
    """Warn (:class:`JointLimitWarning`) at the first sample outside a finite URDF limit.

    Parameters
    ----------
    link : LinkModel
        The arm (its model's lower and upper position limits; infinite ones are none).
    result : SimulationResult
        The run (its logged link positions are checked).
    """
    if len(result) == 0:
        return
    lo = np.asarray(link.model.lowerPositionLimit, float)
    hi = np.asarray(link.model.upperPositionLimit, float)
    q = result.q
    finite_lo, finite_hi = np.isfinite(lo) & (lo > -1e10), np.isfinite(hi) & (hi < 1e10)
    # the common case first: every column within its limits (a column at a time is
    # several times faster than one reduction over the strided log's first axis)
    low, high = np.where(finite_lo, lo - 1e-9, -np.inf), np.where(finite_hi, hi + 1e-9, np.inf)
    bounded = np.flatnonzero(finite_lo | finite_hi)
    if all(low[j] <= q[:, j].min() and q[:, j].max() <= high[j] for j in bounded):
        return
    out = (finite_lo & (q < lo - 1e-9)) | (finite_hi & (q > hi + 1e-9))
    k, j = np.argwhere(out)[0]
    excess = np.zeros_like(q)
    excess = np.where(finite_lo, np.maximum(excess, lo - q), excess)
    excess = np.where(finite_hi, np.maximum(excess, q - hi), excess)
    name = link.joint_names[j]
    warnings.warn(
        f"joint {name!r} leaves its limits [{lo[j]:.4g}, {hi[j]:.4g}] at t = {result.t[k]:.3f} s "
        f"(q = {q[k, j]:.4g}); over the run it goes {np.max(excess[:, j]):.4g} beyond them. The "
        "plant does not stop at limits: check the trajectory or the gains",
        JointLimitWarning,
        stacklevel=3,
    )
