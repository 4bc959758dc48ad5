"""A warning when a run's output Jacobian passes near or through a singularity.

A square J_y that changes the sign of its determinant between two samples has passed
through a singular configuration (for a planar two-link arm: the elbow flipped); a large
condition number means it came close. Either way ASP (eq. (32)) is lost there and the run
may look fine while tracking another branch, so :func:`warn_on_singularities` says when.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import SingularityWarning
from ..outputs.base import Output
from ..result.result import SimulationResult
from ..robot.link_model import LinkModel

__all__ = ["CONDITION_WARNING", "sign_changes", "warn_on_singularities"]

#: cond(J_y) beyond which a run is reported as near a singularity.
CONDITION_WARNING = 1e3


def sign_changes(dets: NDArray[np.float64]) -> NDArray[np.intp]:
    """Indices k where det J_y changes sign between samples k and k + 1 (NaN: no sign).

    Parameters
    ----------
    dets : numpy.ndarray
        det J_y along a path, shape (K,).
    """
    sign = np.sign(np.asarray(dets, float))
    return np.flatnonzero(sign[1:] * sign[:-1] < 0)


def warn_on_singularities(
    output: Output,
    link: LinkModel,
    result: SimulationResult,
    samples: int = 400,
    condition_warning: float = CONDITION_WARNING,
    jacobians: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None = None,
    kinematics: Callable[[int], Any] | None = None,
) -> None:
    """Warn (:class:`SingularityWarning`) with the time if J_y is singular along the run.

    Parameters
    ----------
    output : Output
        The run's output.
    link : LinkModel
        The arm.
    result : SimulationResult
        The run (its logged link angles are checked).
    samples : int, optional
        How many evenly spaced logged samples to check.
    condition_warning : float, optional
        cond(J_y) beyond which to warn.
    jacobians : callable, optional
        ``jacobians(idx)`` → J_y at the logged samples idx, shape (K, m, n): a faster
        evaluation (the compiled engine's); ``output.evaluate`` at each by default.
    kinematics : callable, optional
        ``kinematics(i)`` → what ``output.evaluate`` takes at logged sample i in place of
        ``link`` (a free-floating plant's kinematics at that sample's base pose).
    """
    N = len(result)
    if N < 2 or output.dim != link.n or output.identity_jacobian:
        return
    idx = np.unique(np.linspace(0, N - 1, min(samples, N)).astype(int))
    q, t = result.q[idx], result.t[idx]
    zero = np.zeros(link.n)
    if jacobians is not None:
        Js = jacobians(idx)
    else:
        kin = kinematics or (lambda i: link)
        Js = np.array(
            [output.evaluate(kin(i), qi, zero).jacobian for i, qi in zip(idx, q, strict=True)]
        )
    dets = np.linalg.det(Js)
    with np.errstate(all="ignore"):
        conds = np.linalg.cond(Js)
    flips = sign_changes(dets)
    if flips.size:
        k = int(flips[0])
        warnings.warn(
            SingularityWarning(
                f"the output Jacobian passes through a singularity between t = {t[k]:.3f} s "
                f"and {t[k + 1]:.3f} s (det J_y changes sign: {dets[k]:.3g} -> "
                f"{dets[k + 1]:.3g}); the arm changed configuration branch (e.g. an elbow "
                "flip) and ASP fails there",
                time=float(t[k + 1]),
                crossing=True,
            ),
            stacklevel=3,
        )
    elif np.nanmax(conds) > condition_warning:
        k = int(np.nanargmax(conds))
        warnings.warn(
            SingularityWarning(
                f"the output Jacobian comes near a singularity at t = {t[k]:.3f} s "
                f"(cond J_y = {conds[k]:.3g}, q = {np.round(q[k], 4).tolist()})",
                time=float(t[k]),
            ),
            stacklevel=3,
        )
