"""Check an identified drive against a log it was not fitted to, and write it as a card.

:func:`validate` replays the log's motor torque on the identified plant, open loop, over
windows of ``horizon`` seconds, each started from the log's own state at its beginning:
the link motion it predicts, against the one logged. That state is the measured one, not
the filtered one (a low-passed rate at a window's start is wrong by more than a 10 %
parameter error shows): from the logged angles and the filtered rates, the window's first
:data:`LEAD` seconds fix it by Gauss–Newton on the logged link and motor angles there
(every state entry but the relaxed internal ones), so that what the rest of the window
shows is the model, not its start. An open-loop flexible arm integrates every torque error
twice, so a whole log's replay would measure drift, not the model; a window of a second or
two sees the dynamics (the resonance, the friction, the rotor) the fit is about. It also
reports how well the identified model's inverse dynamics predict the logged motor torque,
sample by sample (no integration). :func:`card_text` writes the fit as an actuator card
(TOML) that ``--motor`` and :func:`fjmanip.motor.load_motor_layer` read.
"""

from __future__ import annotations

from datetime import date
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..io import atomic_write_text
from ..motor.friction import FRICTION_MODELS
from ..motor.hysteresis import HYSTERESIS_MODELS
from ..motor.stiffness import STIFFNESS_MODELS
from ..plant.base import FlexibleJointPlant
from ..robot.link_model import LinkModel
from ..steppers.registry import make_stepper
from .fit import Identification
from .log import DriveLog
from .signals import filtered_signals

__all__ = ["LEAD", "card_text", "validate", "write_card"]

#: The stretch at a window's start whose logged angles fix its initial state, s.
LEAD = 0.05


def validate(
    fit: Identification,
    log: DriveLog,
    link: LinkModel,
    *,
    horizon: float = 1.0,
    substeps: int = 4,
) -> dict[str, Any]:
    """The identified plant against a held-out log (module docstring).

    Parameters
    ----------
    fit : Identification
        The identification (every parameter identified).
    log : DriveLog
        A log not used for the fit.
    link : LinkModel
        The arm.
    horizon : float, optional
        Length of each open-loop window, s.
    substeps : int, optional
        RK4 steps per log sample.

    Returns
    -------
    dict
        ``link_rms_error_rad`` (per joint, over every window), ``link_rms_motion_rad`` (the
        logged motion's spread about each window's start, for scale), ``windows``,
        ``horizon_s``, ``torque_rms_error_Nm`` and ``torque_rms_Nm`` (the inverse model).
    """
    joints = list(link.joint_names)
    lg = log.select(joints)
    plant = FlexibleJointPlant(link, fit.motor_layer())
    f = filtered_signals(lg.t, lg.q, lg.qm, lg.tau, lg.tauj, fit.cutoff, fit.v_eps)
    dt = log.dt
    steps = round(horizon / dt)
    if steps < 2 or steps > f.t.size:
        raise ParameterError("horizon", horizon, f"between {2 * dt:g} s and the log's length")
    first = int(np.searchsorted(lg.t, f.t[0]))
    stepper = make_stepper(plant, dt, substeps, "auto")
    err, spread = [], []
    lead = max(4, min(steps // 2, round(LEAD / dt)))
    for w0 in range(0, f.t.size - steps, steps):
        k0 = first + w0
        z = plant.initial_state(lg.q[k0], f.dq[w0], lg.qm[k0], f.dqm[w0])
        z = _measured_start(plant, stepper, z, lg.tau[k0 : k0 + lead],
                            lg.q[k0 : k0 + lead], lg.qm[k0 : k0 + lead])  # fmt: skip
        pred = [z[: plant.n]]
        for k in range(w0, w0 + steps - 1):
            z = stepper.step(z, lg.tau[first + k])
            pred.append(z[: plant.n])
        measured = lg.q[first + w0 : first + w0 + steps]
        err.append(np.asarray(pred) - measured)
        spread.append(measured - measured[0])
    e, s = np.concatenate(err), np.concatenate(spread)
    from .nonlinear import JointModel

    model = JointModel.of(fit.elements, fit.v_eps)
    predicted_tau = np.column_stack([
        model.predict(np.array([float(j.values[k] or 0.0) for k in model.names]), [f], i)[0]
        for i, j in enumerate(fit.joints)
    ])  # fmt: skip
    terr = predicted_tau - f.tau
    return {
        "horizon_s": float(horizon),
        "windows": len(err),
        "link_rms_error_rad": np.sqrt(np.mean(e**2, axis=0)).tolist(),
        "link_rms_motion_rad": np.sqrt(np.mean(s**2, axis=0)).tolist(),
        "torque_rms_error_Nm": np.sqrt(np.mean(terr**2, axis=0)).tolist(),
        "torque_rms_Nm": np.sqrt(np.mean(f.tau**2, axis=0)).tolist(),
        "log": log.source,
    }


def _rollout(stepper: Any, z: NDArray[np.float64], tau: NDArray[np.float64], n: int
             ) -> NDArray[np.float64]:  # fmt: skip
    """The link and motor angles over len(tau) samples from z, (len(tau), 2n)."""
    out = [z[: 2 * n]]
    for u in tau[:-1]:
        z = stepper.step(z, u)
        out.append(z[: 2 * n])
    return np.asarray(out)


def _measured_start(
    plant: FlexibleJointPlant,
    stepper: Any,
    z: NDArray[np.float64],
    tau: NDArray[np.float64],
    q: NDArray[np.float64],
    qm: NDArray[np.float64],
    iterations: int = 3,
) -> NDArray[np.float64]:
    """The state at a window's start that the logged angles of its lead-in say (module doc)."""
    n = plant.n
    target = np.hstack([q, qm])
    z = np.array(z, float)
    for _ in range(iterations):
        base = _rollout(stepper, z, tau, n)
        r = (base - target).ravel()
        cols = []
        for i in range(4 * n):
            h = 1e-6 * max(1.0, abs(z[i]))
            zp = z.copy()
            zp[i] += h
            cols.append((_rollout(stepper, zp, tau, n) - base).ravel() / h)
        step = np.linalg.lstsq(np.column_stack(cols), -r, rcond=None)[0]
        if not np.all(np.isfinite(step)):
            break
        z[: 4 * n] += step
        if np.max(np.abs(step)) < 1e-12:
            break
    return z


def card_text(fit: Identification, name: str, gear_ratio: Any = 1.0) -> str:
    """The identified drive as an actuator card (TOML, link-side values).

    Parameters
    ----------
    fit : Identification
        The identification (every parameter identified).
    name : str
        The card's name.
    gear_ratio : array_like, optional
        N per joint.
    """
    m = fit.motor_layer(gear_ratio)

    def arr(v: Any) -> str:
        return "[" + ", ".join(f"{float(x):.10g}" for x in np.atleast_1d(v)) + "]"

    lines = [
        "# An actuator card identified by fjmanip identify (link-side values).",
        "[card]",
        f'name = "{name}"',
        f'source = "fjmanip identify, {date.today().isoformat()}, from {", ".join(fit.sources)}"',
        f'measured_from = "{fit.samples} samples, derivative filter cut-off {fit.cutoff:g} Hz, '
        f'elements {", ".join(fit.elements) or "rotor inertia and stiffness"}"',
        f'notes = "joints: {", ".join(j.joint for j in fit.joints)}; see report.json for the '
        'standard errors and what the data could not identify"',
        "",
        "[motor]",
        f"rotor_inertia = {arr(m.rotor_inertia)}",
        f"gear_ratio = {arr(m.gear_ratio)}",
    ]
    if np.any(m.damping > 0):
        lines.append(f"damping = {arr(m.damping)}")
    if np.any(m.backlash > 0):
        lines.append(f"backlash = {arr(m.backlash)}")
    tables = (("stiffness", m.stiffness, STIFFNESS_MODELS),
              ("friction", m.friction, FRICTION_MODELS),
              ("motor_friction", m.motor_friction, FRICTION_MODELS),
              ("hysteresis", m.hysteresis, HYSTERESIS_MODELS))  # fmt: skip
    for table, model, registry in tables:
        if model is None or getattr(model, "is_zero", False):
            continue
        name = next(k for k, cls in registry.items() if cls is type(model))
        lines += ["", f"[{table}]", f'model = "{name}"']
        for key in type(model).toml_keys or ():
            lines.append(f"{key} = {arr(getattr(model, key))}")
    return "\n".join(lines) + "\n"


def write_card(fit: Identification, path: str | Path, name: str, gear_ratio: Any = 1.0) -> Path:
    """Write :func:`card_text` to a file, atomically.

    Parameters
    ----------
    fit : Identification
        The identification.
    path : str or pathlib.Path
        The TOML file.
    name : str
        The card's name.
    gear_ratio : array_like, optional
        N per joint.
    """
    p = Path(path)
    atomic_write_text(p, card_text(fit, name, gear_ratio))
    return p
