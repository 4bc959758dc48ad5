"""What ``fjmanip identify --friction`` does, apart from parsing its options.

``identify LOG... --friction --model MODEL[,MODEL...] --out DIR [--validate LOG...]``:
read each log (:mod:`~fjmanip.identify.friction.log`), form each joint's friction torque
(:mod:`~fjmanip.identify.friction.prepare`), fit each model with its offset and the
chosen extra terms (:mod:`~fjmanip.identify.friction.fit`), check each fit on the held-out
logs, and write

* ``DIR/report.json``: per joint and model the parameters, standard errors (statistical
  and systematic), ``rms`` (N·m, on the fitted logs), ``validation_rms`` (N·m, per held-out
  log, by file name), the plain least-squares fit of the same model class alone for
  comparison (``plain_rms``, ``plain_validation_rms``), the flags, the residual's
  statistics, v_ε, and which model went into the card;
* ``DIR/card.toml``: the joints' drive with the model of lowest validation RMS (else fit
  RMS) as its ``[friction]`` table (:mod:`~fjmanip.identify.friction.card`), and
  ``DIR/card_<joint>.toml`` for each joint with its own best model, when there are
  several joints; written after the report;
* ``DIR/friction.png``: friction against velocity (the data, each model), and the card
  model's residual against time and position.

The status is ``identified`` when the card's model of every joint carries no flag, and
``flagged`` otherwise (the command then exits 3).
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import ParameterError
from ...io import atomic_write_text, ensure_directory, to_jsonable
from .card import friction_card_text, write_friction_card
from .fit import Extras, ModelFit, fit_segments, plain_fit_rms, validation_rms
from .log import FrictionLog, read_friction_log
from .models import FRICTION_FIT_MODELS, FrictionFitModel, SegmentData, fit_model
from .prepare import JointData, prepare
from .rates import data_v_eps

__all__ = ["default_cutoff", "run_identify_friction"]

_log = logging.getLogger(__name__)


def default_cutoff(logs: Sequence[FrictionLog]) -> float:
    """The derivative filter's default cut-off: 20 Hz, at most a fifth of the sample rate."""
    return min(20.0, 0.2 / max(lg.period for lg in logs))


def _check_models(models: Sequence[str]) -> list[str]:
    out = [m.strip() for m in models if m.strip()]
    if not out:
        raise ParameterError(
            "--model", list(models), f"one or more of {', '.join(FRICTION_FIT_MODELS)}"
        )
    for m in out:
        if m not in FRICTION_FIT_MODELS:
            import difflib

            close = difflib.get_close_matches(m, list(FRICTION_FIT_MODELS), n=1)
            hint = f"; did you mean {close[0]}?" if close else ""
            raise ParameterError(
                "--model", m, f"one of {', '.join(FRICTION_FIT_MODELS)} with --friction{hint}"
            )
    if len(set(out)) != len(out):
        raise ParameterError("--model", out, "each model once")
    return out


def _score(fit: ModelFit) -> float:
    """What ranks the models for the card: mean validation RMS, else the fit's RMS, N·m."""
    return float(np.mean(list(fit.validation_rms.values()))) if fit.validation_rms else fit.rms


def _left_out(fit: ModelFit) -> list[str]:
    p = fit.parameters
    out = [f"sensor offset {p['offset']:.4g} N m"]
    h = fit.extras.harmonics
    if h:
        amp = max(np.hypot(p[f"cos{k}"], p[f"sin{k}"]) for k in range(1, h + 1))
        out.append(
            f"{h} position harmonics (period {fit.extras.position_period:.4g} rad, "
            f"largest amplitude {amp:.4g} N m)"
        )
    if fit.extras.load:
        out.append(f"load-dependent Coulomb {p['load_coulomb']:.4g} per N m of load")
    return out


def run_identify_friction(
    logs: Sequence[str | Path],
    out: str | Path,
    *,
    models: Sequence[str] = ("coulomb_viscous", "stribeck", "lugre", "dahl"),
    robot: str | None = None,
    gravity: bool = False,
    motor: str | None = None,
    validate_logs: Sequence[str | Path] = (),
    cutoff: float | None = None,
    v_eps: float | None = None,
    encoder_resolution: float = 0.0,
    harmonics: int = 0,
    position_period: float | None = None,
    load: bool = False,
    columns: list[str] | None = None,
    name: str = "identified friction",
    figures: bool = True,
) -> dict[str, Any]:
    """Identify friction from joint-torque logs; report, card and figure (module docstring).

    Parameters
    ----------
    logs : sequence of str or pathlib.Path
        The logs fitted to (CSV or ``.csv.gz``).
    out : str or pathlib.Path
        The output folder.
    models : sequence of str, optional
        Models of :data:`~fjmanip.identify.friction.models.FRICTION_FIT_MODELS`.
    robot : str, optional
        The arm (a URDF path or a robot name): required for ``tauj`` logs and ``load``;
        it also gives the card's base drive and the gravity check.
    gravity : bool, optional
        Subtract gravity with the rigid-body model (``tauj`` logs).
    motor : str, optional
        The card's base drive (a motor file or card) instead of the representative one.
    validate_logs : sequence of str or pathlib.Path, optional
        Held-out logs of the same joints.
    cutoff : float, optional
        The derivative filter's cut-off, Hz (:func:`default_cutoff` by default).
    v_eps : float, optional
        The sign regularisation, rad/s; from the data by default
        (:func:`~fjmanip.identify.friction.rates.data_v_eps`).
    encoder_resolution : float, optional
        One encoder count, rad, the least v_ε / period (0: unknown).
    harmonics, position_period, load
        The extra terms (:class:`~fjmanip.identify.friction.fit.Extras`).
    columns : sequence of str, optional
        ``NAME=HEADER`` renames of every log's headers (``--column``).
    name : str, optional
        The card's name.
    figures : bool, optional
        Write ``friction.png``.

    Returns
    -------
    dict
        The report (``report.json``) with ``files``.
    """
    names = _check_models(models)
    if v_eps is not None and not (np.isfinite(v_eps) and v_eps > 0):
        raise ParameterError(
            "v_eps", v_eps, "finite and > 0, rad/s (--v-eps), or left out to take it from the data"
        )
    if not (np.isfinite(encoder_resolution) and encoder_resolution >= 0):
        raise ParameterError(
            "encoder_resolution", encoder_resolution, "finite and >= 0, rad (--encoder-resolution)"
        )
    if cutoff is not None and not (np.isfinite(cutoff) and cutoff > 0):
        raise ParameterError("cutoff", cutoff, "finite and > 0, Hz (--cutoff)")
    if gravity and robot is None:
        raise ParameterError("--gravity", True, "--robot ROBOT: gravity is the arm's")
    if motor is not None and robot is None:
        raise ParameterError("--motor", motor, "--robot ROBOT beside it (the joints' entries)")
    extras = Extras(harmonics, position_period, 0.0, load)
    directory = ensure_directory(out)
    fitted = [read_friction_log(p, columns=columns) for p in logs]
    if not fitted:
        raise ParameterError("logs", [], "one friction log or more")
    held = [read_friction_log(p, columns=columns) for p in validate_logs]
    joints = list(fitted[0].joints)
    for lg in [*fitted, *held]:
        if sorted(lg.joints) != sorted(joints):
            raise ParameterError(
                f"{lg.source}: joints",
                list(lg.joints),
                f"the same joints as {fitted[0].source} ({', '.join(joints)})",
            )
    link = gravity_link = None
    if robot is not None:
        from ...robot.loading import load_robot

        link = load_robot(robot, gravity=gravity)
        if not gravity:
            gravity_link = load_robot(robot, gravity=True)
    fc = default_cutoff([*fitted, *held]) if cutoff is None else float(cutoff)

    def data(lg: FrictionLog, c: float) -> JointData:
        return prepare(lg, c, link=link, gravity_link=gravity_link, need_load=load)

    prepared = [data(lg, fc) for lg in fitted]
    checks = [data(lg, fc) for lg in held]
    logged = all(p.rates_logged for p in prepared)
    alt_cutoffs = (
        []
        if logged
        else [c for c in (0.5 * fc, 2.0 * fc) if c < 0.45 / max(lg.period for lg in fitted)]
    )
    alternatives = [[data(lg, c) for lg in fitted] for c in alt_cutoffs]
    _log.info(
        "identifying %s friction of %s from %d log(s) ...",
        ", ".join(names),
        ", ".join(joints),
        len(fitted),
    )
    report_joints: list[dict[str, Any]] = []
    best: dict[str, tuple[ModelFit, FrictionFitModel]] = {}
    everything: dict[str, dict[str, tuple[ModelFit, FrictionFitModel]]] = {}
    for j in joints:
        segs: list[SegmentData] = [s for p in prepared for s in p.joints[j]]
        if v_eps is None:
            joint_v_eps = data_v_eps(
                [(s.t, s.v if logged else s.q) for s in segs],
                fc,
                encoder_resolution,
                logged=logged,
            )
        else:
            joint_v_eps = float(v_eps)
        grav = None
        if gravity_link is not None and all(j in p.gravity for p in prepared):
            grav = np.concatenate([p.gravity[j] for p in prepared])
        entry: dict[str, Any] = {"joint": j, "v_eps": joint_v_eps, "models": {}}
        fits: dict[str, tuple[ModelFit, FrictionFitModel]] = {}
        for m in names:
            model = fit_model(m, joint_v_eps)
            alt = [[s for p in a for s in p.joints[j]] for a in alternatives]
            fit = fit_segments(j, model, extras, segs, refit=alt, gravity=grav)
            held_rms: list[float] = []
            for lg, chk in zip(held, checks, strict=True):
                key = Path(lg.source).name
                zeroed, carried = validation_rms(fit, model, chk.joints[j])
                fit.validation_rms[key] = zeroed
                fit.validation_rms_fitted_offset[key] = carried
                held_rms.append(zeroed)
            plain, plain_checks = plain_fit_rms(model, segs, [chk.joints[j] for chk in checks])
            keys = [Path(lg.source).name for lg in held]
            plain_held = {k: v[1] for k, v in zip(keys, plain_checks, strict=True)}
            plain_zeroed = {k: v[0] for k, v in zip(keys, plain_checks, strict=True)}
            entry["models"][m] = {
                **fit.report(),
                "plain_rms": plain,
                "plain_validation_rms": plain_held,
                "plain_validation_rms_rezeroed": plain_zeroed,
                "extras": {
                    "harmonics": fit.extras.harmonics,
                    "position_period": fit.extras.position_period,
                    "position_origin": fit.extras.position_origin,
                    "load": fit.extras.load,
                },
            }
            fits[m] = (fit, model)
            _log.info(
                "%s %s: rms %.4g N m%s",
                j,
                m,
                fit.rms,
                f", validation {np.mean(held_rms):.4g} N m" if held_rms else "",
            )

        choice = min(fits, key=lambda m: _score(fits[m][0]))
        best[j] = fits[choice]
        everything[j] = fits
        entry["card_model"] = choice
        entry["card_basis"] = "validation_rms" if held else "rms"
        entry["flags"] = fits[choice][0].flags
        report_joints.append(entry)
    flagged = {j: best[j][0].flags for j in joints if best[j][0].flags}
    report: dict[str, Any] = {
        "kind": "friction",
        "status": "flagged" if flagged else "identified",
        "logs": [lg.source for lg in fitted],
        "validate": [lg.source for lg in held],
        "timing": {Path(lg.source).name: lg.timing() for lg in [*fitted, *held]},
        "rates": "logged"
        if logged
        else f"computed (cut-off {fc:g} Hz; systematic part "
        f"from {', '.join(f'{c:g}' for c in alt_cutoffs) or 'no other'} Hz)",
        "cutoff_hz": fc,
        "robot": robot,
        "gravity": bool(gravity),
        "torque": "tauj minus the rigid-body model" if fitted[0].tauj is not None else "tauf",
        "joints": report_joints,
    }
    files: list[str] = []
    card_note = None
    cards: list[tuple[Path, str]] = []
    if link is None:
        card_note = (
            "no card: give --robot ROBOT (its representative rotor and spring) or "
            "--robot with --motor FILE for the rest of the drive"
        )
    else:
        from ...motor.cards import load_motor_layer
        from ...plant.representative import representative_motor_layer

        base = load_motor_layer(motor, n=link.n) if motor else representative_motor_layer(link)
        base_name = f"from {motor}" if motor else f"the representative drive of {link.name}"
        index = [list(link.joint_names).index(j) for j in joints]
        # one model for every joint: the least sum of each joint's score over its best's
        common = min(
            names,
            key=lambda m: sum(
                _score(everything[j][m][0]) / max(_score(best[j][0]), 1e-300) for j in joints
            ),
        )
        one = [everything[j][common] for j in joints]
        cards.append(
            (
                directory / "card.toml",
                friction_card_text(
                    joints,
                    [m.table(f.parameters) for f, m in one],
                    base,
                    index,
                    name=name,
                    sources=report["logs"],
                    base_name=base_name,
                    left_out=[f"{f.joint}: {x}" for f, _ in one for x in _left_out(f)],
                ),
            )
        )
        report["card_model"] = common
        if len(joints) > 1:
            for j, i in zip(joints, index, strict=True):
                f, fm = best[j]
                cards.append(
                    (
                        directory / f"card_{j}.toml",
                        friction_card_text(
                            [j],
                            [fm.table(f.parameters)],
                            base,
                            [i],
                            name=f"{name} ({j})",
                            sources=report["logs"],
                            base_name=base_name,
                            left_out=_left_out(f),
                        ),
                    )
                )
    report["card_note"] = card_note
    names_out = [str(p) for p, _ in cards]
    if figures:
        names_out.append(str(directory / "friction.png"))
    report["files"] = [str(directory / "report.json"), *names_out]
    atomic_write_text(directory / "report.json", json.dumps(to_jsonable(report), indent=2))
    files.append(str(directory / "report.json"))
    for path, text in cards:
        files.append(str(write_friction_card(path, text)))
    if figures:
        from ...result.figures import save_figure
        from .figures import friction_figure

        fig = friction_figure({j: everything[j] for j in joints}, prepared, best)
        files.append(str(save_figure(fig, directory / "friction.png")))
    return report
