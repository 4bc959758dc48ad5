"""The identification's regressor and its verdict: the equations, the weights, what is known.

:func:`joint_system` builds a joint's motor, link (and torque-sensor) equations, linear in
the drive's parameters (:func:`parameter_names`); :func:`scaled_condition` is the
condition number of a regressor with unit-norm columns; :func:`judge` turns a fit's
Jacobian and residual into standard errors, the condition number, the rank, the
correlations and the parameters the data does not identify, each with why
(:class:`JointFit`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .signals import friction_columns

__all__ = [
    "CORRELATION_LIMIT",
    "DEPENDENCE_LIMIT",
    "RANK_TOLERANCE",
    "RELATIVE_ERROR_LIMIT",
    "JointFit",
    "joint_system",
    "judge",
    "parameter_names",
    "scaled_condition",
]

#: Singular values of the scaled regressor below this share of the largest: unidentifiable.
RANK_TOLERANCE = 1e-6
#: Estimates correlated beyond this cannot be told apart: both are named, neither returned.
CORRELATION_LIMIT = 0.999
#: An estimate whose standard error exceeds this share of its size is not determined.
RELATIVE_ERROR_LIMIT = 0.25
#: An estimate correlated beyond this with an undetermined one is not reported either.
DEPENDENCE_LIMIT = 0.9

_FRICTION = ("coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg")


def parameter_names(elements: Sequence[str]) -> list[str]:
    """The linear parameters of a joint for these elements, in the regressor's order."""
    names = ["rotor_inertia", "stiffness"]
    if "damping" in elements:
        names.append("damping")
    if "motor_friction" in elements:
        names += [f"motor_{k}" for k in _FRICTION]
    if "friction" in elements:
        names += [f"link_{k}" for k in _FRICTION]
    return names


@dataclass
class JointFit:
    """One joint's estimates and what the data says about them."""

    joint: str
    values: dict[str, float | None]
    stderr: dict[str, float | None]
    condition_number: float
    rank: int
    unidentifiable: list[str] = field(default_factory=list)
    correlated: list[tuple[str, str, float]] = field(default_factory=list)
    residual_rms: dict[str, float] = field(default_factory=dict)
    why: dict[str, str] = field(default_factory=dict)
    #: Every estimate, the unidentified ones too (a start for a refit; not a result).
    raw: dict[str, float] = field(default_factory=dict)
    #: The link equation's residual of the linear fit, (K',), N·m (for the gravity check).
    link_residual: NDArray[np.float64] | None = field(default=None, repr=False)
    #: The standard errors before the systematic part was added (the data's noise alone).
    statistical: dict[str, float | None] = field(default_factory=dict)
    #: The systematic part: each estimate's largest change at other filter cut-offs.
    systematic: dict[str, float] = field(default_factory=dict)


System = tuple[list[NDArray[np.float64]], list[NDArray[np.float64]]]


def joint_system(
    names: Sequence[str],
    s: dict[str, NDArray[np.float64]],
    i: int,
    link_torque: NDArray[np.float64],
    tauj: NDArray[np.float64] | None,
    v_eps: float,
    defl: NDArray[np.float64],
) -> System:
    """Joint i's motor, link (and sensor) equations: their regressors and right-hand sides.

    Parameters
    ----------
    names : sequence of str
        The linear parameters, in the regressor's column order (:func:`parameter_names`).
    s : dict
        Signals ``q, dq, ddq, qm, dqm, ddqm, tau``, each (K, n), and optionally the
        filtered friction columns ``friction``, ``motor_friction`` (K, n, 4).
    i : int
        The joint.
    link_torque : numpy.ndarray
        [M q̈ + C q̇ + g]_i, (K,), N·m.
    tauj : numpy.ndarray or None
        The torque sensor's reading, (K,).
    v_eps : float
        The friction's regularisation velocity, rad/s.
    defl : numpy.ndarray
        The deflection the spring sees (through the backlash), (K,), rad.
    """
    rate = s["dqm"][:, i] - s["dq"][:, i]
    if "friction" in s:  # the filtered columns (signals.filtered_signals)
        mf, lf = s["motor_friction"][:, i], s["friction"][:, i]
    else:
        mf, lf = friction_columns(s["dqm"][:, i], v_eps), friction_columns(s["dq"][:, i], v_eps)
    motor, linkr, sensor = (np.zeros((defl.size, len(names))) for _ in range(3))
    for c, name in enumerate(names):
        if name == "rotor_inertia":
            motor[:, c] = s["ddqm"][:, i]
        elif name in ("stiffness", "damping"):
            motor[:, c] = linkr[:, c] = sensor[:, c] = defl if name == "stiffness" else rate
        elif name.startswith("motor_"):
            motor[:, c] = mf[:, _FRICTION.index(name[6:])]
        else:
            linkr[:, c] = -lf[:, _FRICTION.index(name[5:])]
    rows, rhs = [motor, linkr], [s["tau"][:, i], link_torque]
    if tauj is not None:
        rows.append(sensor)
        rhs.append(tauj)
    return rows, rhs


def scaled_condition(rows: Sequence[NDArray[np.float64]]) -> float:
    """The condition number of the stacked regressor with unit-norm columns.

    Parameters
    ----------
    rows : sequence of numpy.ndarray
        The equation groups' regressors, each (K, p).
    """
    A = np.vstack(rows)
    A = A / np.maximum(np.linalg.norm(A, axis=0), 1e-300)
    sv = np.linalg.svd(A, compute_uv=False)
    return float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")


def judge(
    joint: str,
    names: list[str],
    estimates: list[float],
    jac: NDArray[np.float64],
    residual: NDArray[np.float64],
    rms: dict[str, float],
    inflation: float = 1.0,
    at_bound: Sequence[str] = (),
) -> JointFit:
    """Standard errors, condition number, rank and correlations of one joint's fit."""
    m, p = jac.shape
    col = np.maximum(np.linalg.norm(jac, axis=0), 1e-300)
    scaled = jac / col
    _, sv, vt = np.linalg.svd(scaled, full_matrices=False)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    rank = int(np.sum(sv > RANK_TOLERANCE * sv[0]))
    values: dict[str, float | None] = dict(zip(names, estimates, strict=True))
    raw = dict(zip(names, [float(e) for e in estimates], strict=True))
    stderr: dict[str, float | None] = dict.fromkeys(names)
    correlated: list[tuple[str, str, float]] = []
    why: dict[str, str] = {
        k: "at its bound in the fit: the data does not place it" for k in at_bound
    }
    if rank < p:  # the directions the data does not see
        weight = np.sum(vt[rank:] ** 2, axis=0)
        for c in range(p):
            if weight[c] > 1e-3:
                why[names[c]] = f"in the regressor's null space (rank {rank} of {p})"
    else:
        sigma2 = inflation * float(residual @ residual) / max(m - p, 1)
        cov = np.linalg.inv(scaled.T @ scaled) * sigma2 / np.outer(col, col)
        se = np.sqrt(np.maximum(np.diag(cov), 0.0))
        stderr = dict(zip(names, se.tolist(), strict=True))
        corr = cov / np.outer(se, se)
        for a in range(p):
            for c in range(a + 1, p):
                if abs(corr[a, c]) > CORRELATION_LIMIT:
                    correlated.append((names[a], names[c], float(corr[a, c])))
                    for x, y in ((a, c), (c, a)):
                        why[names[x]] = f"correlated with {names[y]} ({corr[a, c]:+.4f})"
        for k, e in zip(names, se, strict=True):
            est = values[k] or 0.0
            if k not in why and e > RELATIVE_ERROR_LIMIT * abs(est):
                why[k] = (f"standard error {e:.3g} against the estimate {est:.3g}: not "
                          "determined (zero, or not excited above the noise)")  # fmt: skip
        # an estimate that leans on an undetermined one is only as good as that one
        for a in range(p):
            if names[a] in why:
                continue
            for c in range(p):
                if names[c] in why and abs(corr[a, c]) > DEPENDENCE_LIMIT:
                    why[names[a]] = (f"correlated ({corr[a, c]:+.3f}) with {names[c]}, which "
                                     "the data does not determine")  # fmt: skip
                    break
    unident = [k for k in names if k in why]
    for name in unident:
        values[name] = stderr[name] = None
    return JointFit(joint, values, stderr, cond, rank, unident, correlated, rms, why, raw)
