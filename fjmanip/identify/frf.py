r"""The measured frequency response of each joint's drive, against the identified model's.

``fjmanip frf LOG --robot ROBOT --out DIR``: from a drive log (motor torque τ, link angle
q and motor angle q_m, link side), per joint, the non-parametric frequency responses
τ → q and τ → q_m by the H1 estimate with Welch averaging,

    H1(f) = S_uy(f) / S_uu(f),      γ²(f) = |S_uy(f)|² / (S_uu(f) S_yy(f)),

(``scipy.signal.csd`` and ``welch``: Hann windows of ``segment`` seconds, half
overlapping; Bendat and Piersol, *Random Data*, 4th ed., 2010, §9.1), with the coherence
γ² that says where the estimate can be trusted (γ² near 1: the output is the input's,
linearly; low: noise, nonlinearity, or no excitation there). H1 is unbiased by noise on
the output; on a log taken in closed loop it is the plant's response only where the
torque's own noise is small, which the coherence shows too.

The model's response is the identified drive (``--motor`` a card, or, by default, the
rotor inertia, stiffness and damping identified from the same log by
:func:`~fjmanip.identify.identify`) on the arm's links, linearised at the log's mean
configuration with the friction left out (a friction has no frequency response; its
slope at rest would stand in for a damping the joint does not have):
G(jω) = C (jωI − A)⁻¹ B, joint i's torque to its own link and motor angles.

The resonance is where |τ → q| ω² peaks (the rigid body's 1/ω² taken out: the joint's
elastic mode, ω_r² = k (1/J_m + 1/J_l) for one joint), in the data over the band from the
lowest to the highest frequency of coherence above :data:`COHERENCE_MIN` (at a lightly
damped peak itself the coherence dips: the response changes within a bin), and in the
model over the same band; the coherence at the peak and the model's lightly damped
eigenfrequencies are reported beside it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..io import atomic_write_text, ensure_directory, to_jsonable
from ..motor.layer import MotorLayer
from ..plant.base import FlexibleJointPlant
from ..plant.linearization import lightly_damped, linearize
from ..robot.link_model import LinkModel
from .log import DriveLog

__all__ = ["COHERENCE_MIN", "h1_estimate", "model_response", "resonance", "run_frf"]

#: The coherence above which a frequency counts as measured.
COHERENCE_MIN = 0.8


def h1_estimate(
    u: NDArray[np.float64], y: NDArray[np.float64], dt: float, segment: float
) -> tuple[NDArray[np.float64], NDArray[np.complex128], NDArray[np.float64]]:
    """The H1 estimate of the response u → y and its coherence (module docstring).

    Parameters
    ----------
    u, y : numpy.ndarray
        Input and output samples, (K,) each.
    dt : float
        Sample period, s.
    segment : float
        Welch segment length, s (the frequency resolution is 1 / segment).

    Returns
    -------
    f : numpy.ndarray
        Frequencies, (F,), Hz (the zero frequency left out).
    H : numpy.ndarray
        The response, (F,), complex, y's units per u's.
    coherence : numpy.ndarray
        γ², (F,), in [0, 1].
    """
    from scipy.signal import csd, welch

    nper = round(segment / dt)
    if nper < 16 or nper > u.size:
        raise ParameterError(
            "--segment", segment, f"between {16 * dt:g} s and the log's length {u.size * dt:g} s"
        )
    kw = {"fs": 1.0 / dt, "nperseg": nper, "noverlap": nper // 2, "window": "hann"}
    f, suu = welch(u - np.mean(u), **kw)
    _, syy = welch(y - np.mean(y), **kw)
    _, suy = csd(u - np.mean(u), y - np.mean(y), **kw)
    keep = f > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        h = suy / suu
        coh = np.abs(suy) ** 2 / (suu * syy)
    coh = np.nan_to_num(np.clip(coh.real, 0.0, 1.0))
    return f[keep], np.asarray(h[keep], complex), coh[keep]


def model_response(
    link: LinkModel, motor: MotorLayer, q: NDArray[np.float64], f: NDArray[np.float64]
) -> tuple[NDArray[np.complex128], NDArray[np.complex128], NDArray[np.float64]]:
    """The linearised drive's response at the frequencies f (module docstring).

    Parameters
    ----------
    link : LinkModel
        The arm.
    motor : MotorLayer
        The drive (its friction, hysteresis and backlash left out: the linear part).
    q : numpy.ndarray
        The configuration linearised at, (n,), rad.
    f : numpy.ndarray
        Frequencies, (F,), Hz.

    Returns
    -------
    to_q, to_qm : numpy.ndarray
        (F, n) each: joint i's torque to its own link and motor angle, rad/(N·m).
    modes : numpy.ndarray
        The lightly damped eigenfrequencies
        (:func:`~fjmanip.plant.linearization.lightly_damped`), Hz, ascending.
    """
    n = link.n
    linear = motor.replace(friction=None, motor_friction=None, hysteresis=None,
                           backlash=np.zeros(n))  # fmt: skip
    plant = FlexibleJointPlant(link, linear)
    z = np.concatenate([q, q, np.zeros(2 * n)])
    A, B = linearize(plant, z)
    eye = np.eye(A.shape[0])
    to_q = np.empty((f.size, n), complex)
    to_qm = np.empty((f.size, n), complex)
    for k, fk in enumerate(f):
        g = np.linalg.solve(2j * np.pi * fk * eye - A, B)  # (4n, n)
        to_q[k] = np.diag(g[:n])
        to_qm[k] = np.diag(g[n : 2 * n])
    lam = np.asarray(np.linalg.eigvals(A), complex)
    mag = np.abs(lam)
    # one of each conjugate pair, the rigid body's zero modes left out
    light = lightly_damped(lam) & (lam.imag > 1e-6 * max(mag.max(), 1.0))
    return to_q, to_qm, np.sort(mag[light] / (2 * np.pi))


def resonance(
    f: NDArray[np.float64], h_q: NDArray[np.complex128], band: NDArray[np.bool_]
) -> float | None:
    """The frequency where |H_τq| ω² peaks within ``band``, Hz (None for an empty band).

    Between bins: the vertex of the parabola through the log-magnitudes of the peak's bin
    and its neighbours (a lightly damped mode is narrower than a bin).

    Parameters
    ----------
    f : numpy.ndarray
        Frequencies, (F,), Hz.
    h_q : numpy.ndarray
        The torque-to-link-angle response, (F,).
    band : numpy.ndarray
        (F,) booleans: the frequencies to look at.
    """
    if not np.any(band):
        return None
    weighted = np.log(np.maximum(np.abs(h_q) * (2 * np.pi * f) ** 2, 1e-300))
    idx = np.flatnonzero(band)
    k = int(idx[np.argmax(weighted[idx])])
    if 0 < k < f.size - 1 and band[k - 1] and band[k + 1]:  # the parabola's vertex: sub-bin
        a, b, c = weighted[k - 1 : k + 2]
        curve = a - 2.0 * b + c
        if curve < 0.0:
            return float(f[k] + 0.5 * (a - c) / curve * (f[k + 1] - f[k]))
    return float(f[k])


def run_frf(
    log_path: str | Path,
    robot: str,
    out: str | Path,
    *,
    motor: str | None = None,
    segment: float = 4.0,
    gear_ratio: float = 1.0,
    motor_side: bool = False,
    cutoff: float = 20.0,
    figures: bool = True,
) -> dict[str, Any]:
    """``fjmanip frf``: the measured response, the model's, and the resonances (module doc).

    Parameters
    ----------
    log_path : str or pathlib.Path
        A drive log (:func:`~fjmanip.identify.read_drive_log`).
    robot : str
        The arm.
    out : str or pathlib.Path
        The output folder: ``report.json``, ``frf.csv``, ``frf.png``.
    motor : str, optional
        The model's drive (a card or motor file); by default identified from the log.
    segment : float, optional
        Welch segment length, s.
    gear_ratio, motor_side
        As ``fjmanip identify``'s (a log of the motor's own readings).
    cutoff : float, optional
        The identification's filter cut-off, Hz, when the drive is identified here.
    figures : bool, optional
        Write the Bode figure.

    Returns
    -------
    dict
        The report: per joint the resonance in the data and in the model, the coherence
        there, the model's lightly damped modes, and the files.
    """
    from ..motor.cards import load_motor_layer
    from ..robot.loading import load_robot
    from .fit import identify
    from .log import read_drive_log

    if not (np.isfinite(segment) and segment > 0):
        raise ParameterError("--segment", segment, "finite and > 0, s")
    lg: DriveLog = read_drive_log(log_path)
    if motor_side:
        lg = lg.to_link_side(gear_ratio)
    link = load_robot(robot) if lg.gravity is None else load_robot(robot, gravity=lg.gravity)
    lg = lg.select(list(link.joint_names))
    dt = lg.dt
    source = motor
    note = None
    layer: MotorLayer | None = None
    if motor is not None:
        layer = load_motor_layer(motor, n=link.n)
    else:
        fit = identify([lg], link, ("damping",), cutoff=cutoff)
        source = "identified from the log (rotor inertia, stiffness, damping)"
        if not fit.identified and all(k.endswith(".damping") for k in fit.unidentified()):
            fit = identify([lg], link, (), cutoff=cutoff)
            source = "identified from the log (rotor inertia, stiffness; no damping found)"
        if fit.identified:
            layer = fit.motor_layer()
        else:
            source = None
            note = f"no model: {', '.join(fit.unidentified())} not identified from the log"
    directory = ensure_directory(out)
    q_mean = np.mean(lg.q, axis=0)
    joints: list[dict[str, Any]] = []
    curves: dict[str, NDArray[Any]] = {}
    model_q = model_qm = None
    modes: NDArray[np.float64] = np.zeros(0)
    for i, name in enumerate(lg.joints):
        f, hq, cq = h1_estimate(lg.tau[:, i], lg.q[:, i], dt, segment)
        _, hm, cm = h1_estimate(lg.tau[:, i], lg.qm[:, i], dt, segment)
        if layer is not None and model_q is None:
            model_q, model_qm, modes = model_response(link, layer, q_mean, f)
        coherent = cq >= COHERENCE_MIN
        band = np.zeros_like(coherent)
        if np.any(coherent):  # the range the data measure (leakage dips the peak's own)
            idx = np.flatnonzero(coherent)
            band[idx[0] : idx[-1] + 1] = True
        fr = resonance(f, hq, band)
        entry: dict[str, Any] = {
            "joint": name,
            "resonance_data_hz": fr,
            "coherent_band_hz": [float(f[band].min()), float(f[band].max())]
            if np.any(band)
            else None,
            "coherent_share_of_band": float(np.mean(coherent[band])) if np.any(band) else 0.0,
            "coherence_at_resonance": None if fr is None else float(cq[np.argmin(abs(f - fr))]),
        }
        if model_q is not None:
            entry["resonance_model_hz"] = resonance(f, model_q[:, i], band)
            entry["model_modes_hz"] = modes.tolist()
            if fr is not None and entry["resonance_model_hz"] is not None:
                entry["resonance_ratio_model_to_data"] = entry["resonance_model_hz"] / fr
        joints.append(entry)
        curves[name] = np.column_stack([
            f, np.abs(hq), np.angle(hq, deg=True), cq, np.abs(hm), np.angle(hm, deg=True), cm,
            *( [np.abs(model_q[:, i]), np.angle(model_q[:, i], deg=True),
                np.abs(model_qm[:, i]), np.angle(model_qm[:, i], deg=True)]
              if model_q is not None and model_qm is not None else []),
        ])  # fmt: skip
    files = [str(directory / "report.json"), str(directory / "frf.csv")]
    if figures:
        files.append(str(directory / "frf.png"))
    report = {
        "kind": "frf",
        "log": lg.source,
        "method": f"H1, Welch (Hann, {segment:g} s segments, half overlap), "
        f"resolution {1 / segment:g} Hz",
        "coherence_min": COHERENCE_MIN,
        "model": source,
        "model_note": note,
        "joints": joints,
        "files": files,
    }
    atomic_write_text(directory / "report.json", json.dumps(to_jsonable(report), indent=2))
    atomic_write_text(directory / "frf.csv", _csv(curves, model_q is not None))
    if figures:
        from ..result.figures import save_figure

        save_figure(_bode(curves, joints, model_q is not None), directory / "frf.png")
    return report


def _csv(curves: dict[str, NDArray[Any]], model: bool) -> str:
    names = ["q_mag", "q_phase_deg", "q_coherence", "qm_mag", "qm_phase_deg", "qm_coherence"]
    if model:
        names += ["model_q_mag", "model_q_phase_deg", "model_qm_mag", "model_qm_phase_deg"]
    lines: list[str] = []
    for joint, c in curves.items():
        if not lines:
            lines.append(",".join(["joint", "f_hz", *names]))
        lines += [",".join([joint, *(f"{x:.8g}" for x in row)]) for row in c]
    return "\n".join(lines) + "\n"


def _bode(curves: dict[str, NDArray[Any]], joints: Sequence[dict[str, Any]], model: bool) -> Any:
    """Magnitude, phase and coherence of each joint, data and model, the resonances marked."""
    import matplotlib.pyplot as plt

    n = len(curves)
    fig, axes = plt.subplots(3, n, figsize=(5.0 * n, 8.0), sharex="col", squeeze=False)
    for col, ((name, c), entry) in enumerate(zip(curves.items(), joints, strict=True)):
        mag, ph, coh = axes[0, col], axes[1, col], axes[2, col]
        f = c[:, 0]
        for k, label, colour in ((1, "τ → q", "C0"), (4, "τ → q_m", "C1")):
            good = c[:, k + 2] >= COHERENCE_MIN  # the coherent points bold, the rest faint
            mag.loglog(f[good], c[good, k], ".", ms=3, color=colour, label=f"{label}, measured")
            mag.loglog(f[~good], c[~good, k], ".", ms=1, color=colour, alpha=0.2)
            ph.semilogx(f[good], c[good, k + 1], ".", ms=3, color=colour)
            ph.semilogx(f[~good], c[~good, k + 1], ".", ms=1, color=colour, alpha=0.2)
            coh.semilogx(f, c[:, k + 2], color=colour, label=label)
        if model:
            mag.loglog(f, c[:, 7], "-", color="C0", lw=1.2, label="τ → q, model")
            mag.loglog(f, c[:, 9], "-", color="C1", lw=1.2, label="τ → q_m, model")
            ph.semilogx(f, c[:, 8], "-", color="C0", lw=1.2)
            ph.semilogx(f, c[:, 10], "-", color="C1", lw=1.2)
        if entry["coherent_band_hz"]:
            lo, hi = entry["coherent_band_hz"]
            coh.set_xlim(0.5 * lo, 3.0 * hi)
        coh.axhline(COHERENCE_MIN, color="0.6", lw=0.8, ls="--")
        for key, style in (("resonance_data_hz", "-"), ("resonance_model_hz", ":")):
            if entry.get(key):
                for ax in (mag, ph, coh):
                    ax.axvline(entry[key], color="k", lw=0.8, ls=style)
        seen = entry["resonance_data_hz"] or float("nan")
        mod = entry.get("resonance_model_hz") or float("nan")
        mag.set_title(f"{name}: resonance {seen:.3g} Hz (model {mod:.3g} Hz)")
        mag.set_ylabel("|H| (rad/(N·m))")
        ph.set_ylabel("phase (deg)")
        coh.set_ylabel("coherence γ²")
        coh.set_xlabel("frequency (Hz)")
        coh.set_ylim(0, 1.05)
        mag.legend(fontsize=7)
    fig.tight_layout()
    return fig
