"""The paper's six cases end to end: run, measure, compare with the paper, summarise."""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._optional import optional_import
from ..analysis.metrics import polyline_metrics
from ..controllers.base import Controller
from ..controllers.manifold_correction import CorrectedComposite
from ..errors import ParameterError, SimulationDiverged
from ..io import atomic_write_text, ensure_directory, to_jsonable
from ..loop.closed_loop import build_loop
from ..loop.engine import run_loop
from ..result.result import SimulationResult
from ..versions import versions
from .preset import (
    PAPER,
    PAPER_CASES,
    PAPER_REPORTED,
    paper_controller,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_plant,
    paper_robot,
    paper_trajectory,
    plant_from_name,
)

__all__ = [
    "ALL_CASES",
    "CaseOutcome",
    "format_table",
    "parse_cases",
    "run_case",
    "run_paper",
    "summary_to_pandas",
]

_log = logging.getLogger(__name__)

#: The six cases: (plant, controller).
ALL_CASES: tuple[tuple[str, str], ...] = tuple(
    (p, c) for p in PAPER_CASES for c in ("dmsac", "dsac")
)


@dataclass
class CaseOutcome:
    """One case's result and metrics."""

    plant: str
    controller: str
    variant: str
    result: SimulationResult
    metrics: dict[str, Any]
    wall_time_s: float

    def summary(self) -> dict[str, Any]:
        """The case's entry of ``summary.json``."""
        m = self.metrics
        base = self.plant.split(":")[0]
        return {
            "plant": self.plant,
            "controller": self.controller,
            "gains": self.variant,
            "status": self.result.status,
            "diverged_at_s": self.result.diverged_at,
            "overshoot_m": m["overshoot_m"],
            "peak_torque_Nm": m["peak_torque_Nm"],
            "peak_torque_after_1s_Nm": m["peak_torque_after_1s_Nm"],
            "rms_error_m": m["rms_error_m"],
            "max_error_m": m["max_error_m"],
            "segments": m["segments"],
            "ideal_model_error_rms_m": m["ideal_model_error_rms_m"],
            "gain_peaks": m["gain_peaks"],
            "wall_time_s": self.wall_time_s,
            "paper": {
                k: list(v) if isinstance(v, tuple) else v
                for k, v in PAPER_REPORTED.get((base, self.controller), {}).items()
            },
        }


def parse_cases(specs: Sequence[str] | None) -> list[tuple[str, str]]:
    """Parse ``["nominal-dsac", "soft", "dmsac", ...]`` into (plant, controller) pairs.

    A plant name alone selects both controllers, a controller alone all plants;
    ``nonlinear:consistent`` is the nonlinear plant with the rotor inertia on M.
    """
    if not specs:
        return list(ALL_CASES)
    out: list[tuple[str, str]] = []
    for spec in specs:
        plant, _, ctrl = spec.partition("-")
        if plant in ("dsac", "dmsac") and not ctrl:
            pairs = [(p, plant) for p in PAPER_CASES]
        elif (plant.split(":")[0] in PAPER_CASES or plant == "rigid") and ctrl in (
            "",
            "dsac",
            "dmsac",
        ):
            pairs = [(plant, c) for c in ("dmsac", "dsac")] if not ctrl else [(plant, ctrl)]
        else:
            raise ParameterError(
                "case",
                spec,
                "PLANT-CONTROLLER with PLANT in nominal, soft, nonlinear, "
                "nonlinear:consistent, rigid and CONTROLLER in dsac, dmsac (or either alone)",
            )
        out.extend(p for p in pairs if p not in out)
    return out


def run_case(
    plant: str,
    controller: str,
    substeps: int | str = "auto",
    progress: Callable[[float, float], None] | None = None,
    duration: float | None = None,
    variant: str = "paper",
    backend: str = "auto",
    manifold_correction: bool = False,
) -> CaseOutcome:
    """Run one case of the paper's benchmark (gains ``"paper"`` or ``"leaky"``).

    With ``manifold_correction`` the law runs as
    :class:`~fjmanip.controllers.CorrectedComposite` on the nominal plant's model (the
    integral-manifold term the composite drops), and the outcome's controller is named
    ``"<law>+manifold"``.
    """
    fjp = plant_from_name(plant, paper_robot())
    traj = paper_trajectory()
    t0 = time.perf_counter()
    law: Controller = paper_controller(controller, variant=variant)
    if manifold_correction:
        law = CorrectedComposite(law, paper_plant("nominal", paper_robot()), paper_output(),
                                 paper_ideal_model())  # fmt: skip
        controller = f"{controller}+manifold"
    loop = build_loop(
        fjp,
        law,
        output=paper_output(),
        trajectory=traj,
        ideal_model=paper_ideal_model(),
        duration=PAPER.duration if duration is None else duration,
        dt=PAPER.control_period,
        q0=paper_initial_configuration(),
        substeps=substeps,
        backend=backend,
    )
    try:
        res = run_loop(loop, progress=progress)
    except SimulationDiverged as exc:
        res = exc.result
    wall = time.perf_counter() - t0
    return CaseOutcome(plant, controller, variant, res, polyline_metrics(res, traj), wall)


def _fmt(v: Any, nd: int = 3) -> str:
    if v is None:
        return "—"
    if isinstance(v, list | tuple):
        return ", ".join(_fmt(x, nd) for x in v)
    return f"{v:.{nd}f}"


def format_table(outcomes: Sequence[CaseOutcome]) -> str:
    """A plain-text table, this project against the paper, one block per case."""
    lines = [
        f"{'case':<24} {'status':<16} {'overshoot 1,2,3 (m)':<24} {'peak tau (N·m)':<16} "
        f"{'peak tau t>1s':<16} {'rms err (m)':<10}"
    ]
    for o in outcomes:
        s = o.summary()
        p = s["paper"]
        case = o.plant + " " + o.controller
        if s["status"] == "ok":
            lines.append(
                f"{case:<24} {'ok':<16} {_fmt(s['overshoot_m']):<24} "
                f"{_fmt(s['peak_torque_Nm'], 1):<16} {_fmt(s['peak_torque_after_1s_Nm'], 1):<16} "
                f"{_fmt(s['rms_error_m'], 4):<10}"
            )
        else:  # the run's last numbers are the blow-up, not results
            st = f"diverged at {s['diverged_at_s']:.2f} s"
            lines.append(f"{case:<24} {st:<16} {'—':<24} {'—':<16} {'—':<16} {'—':<10}")
        lines.append(
            f"{'  paper':<24} {'':<16} {_fmt(p.get('overshoot_m')):<24} "
            f"{_fmt(p.get('peak_torque_Nm'), 1):<16} "
            f"{_fmt(p.get('peak_torque_after_1s_Nm'), 1):<16} {'':<10}"
        )
    return "\n".join(lines)


def run_paper(
    out_dir: str | Path,
    cases: Sequence[tuple[str, str]] | None = None,
    substeps: int | str = "auto",
    figures: bool = True,
    log: Callable[[str], None] | None = None,
    duration: float | None = None,
    variant: str = "paper",
    backend: str = "auto",
    animate: bool = False,
    table: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run the cases, write results, figures and ``summary.json``; return the summary.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        The folder (created; an :class:`~fjmanip.errors.OutputPathError` before anything
        runs if it cannot be written).
    cases : sequence of (str, str), optional
        (plant, controller) pairs; all six by default.
    substeps : int or "auto", optional
        RK4 steps per 1 ms sample (``"auto"``: from the fastest plant mode; one here).
    figures : bool, optional
        Write the PNG figures.
    log : callable, optional
        Where progress lines go (the module's logger, at level INFO, by default).
    duration : float, optional
        Override the 60 s run, s.
    variant : {"paper", "leaky"}, optional
        The gain set.
    backend : str, optional
        The plant stepper.
    animate : bool, optional
        Also write ``<case>.mp4`` (or ``.gif`` without an encoder) of each case, at 4×.
    table : callable, optional
        Where the comparison table goes at the end (``log`` by default; the command line
        prints it on standard output).

    Notes
    -----
    On ``KeyboardInterrupt`` (Ctrl-C) the cases finished so far are kept and summarised in
    ``summary.json`` (with ``"interrupted": true``), then the interrupt propagates.
    """
    log = _log.info if log is None else log
    out = ensure_directory(out_dir)
    cases = list(cases or ALL_CASES)
    outcomes: list[CaseOutcome] = []
    t_all = time.perf_counter()
    try:
        for i, (plant, ctrl) in enumerate(cases, 1):
            args = (substeps, duration, variant, backend, animate)
            o = _run_and_write(i, len(cases), plant, ctrl, out, figures, log, *args)
            outcomes.append(o)  # summarised from here on, even if interrupted next
            r = o.result
            status = "ok" if r.status == "ok" else f"diverged at {r.diverged_at:.2f} s"
            log(f"[{i}/{len(cases)}] {plant} {ctrl}: {status} in {o.wall_time_s:.1f} s")
    except KeyboardInterrupt:
        _write_summary(out, outcomes, t_all, substeps, variant, interrupted=True)
        raise
    summary = _write_summary(out, outcomes, t_all, substeps, variant, interrupted=False)
    (log if table is None else table)(format_table(outcomes))
    return summary


def _run_and_write(
    i: int,
    total: int,
    plant: str,
    ctrl: str,
    out: Path,
    figures: bool,
    log: Callable[[str], None],
    substeps: int | str,
    duration: float | None,
    variant: str,
    backend: str,
    animate: bool = False,
) -> CaseOutcome:
    """One case of :func:`run_paper`: run, save the result, its figures and animation."""
    tag = f"[{i}/{total}] {plant} {ctrl}"

    def progress(t: float, T: float) -> None:
        if round(t) % 10 == 0:
            _log.debug("%s: t = %5.1f / %.0f s", tag, t, T)

    o = run_case(plant, ctrl, substeps, progress, duration, variant, backend)
    name = f"{plant.replace(':', '_')}_{ctrl}"
    o.result.save(out / f"{name}.npz")
    if figures:
        from ..result.figures import save_case_figures  # matplotlib: only when drawing

        save_case_figures(o.result, paper_trajectory(), out, name, f"{ctrl.upper()}, {plant}")
    if animate:
        video = o.result.animate(out / f"{name}.mp4", paper_robot(), trajectory=paper_trajectory(),
                                 progress=False)  # fmt: skip
        log(f"{tag}: wrote {video}")
    return o


def _write_summary(
    out: Path,
    outcomes: Sequence[CaseOutcome],
    t_all: float,
    substeps: int | str,
    variant: str,
    interrupted: bool,
) -> dict[str, Any]:
    summary = {
        "cases": [o.summary() for o in outcomes],
        "interrupted": interrupted,
        "versions": versions(),
        "wall_time_s": time.perf_counter() - t_all,
        "settings": {
            "substeps": substeps,
            "substeps_used": sorted({int(o.result.metadata["substeps"]) for o in outcomes}),
            "backend": sorted({str(o.result.metadata.get("backend")) for o in outcomes}),
            "control_period_s": PAPER.control_period,
            "gains": variant,
        },
    }
    text = json.dumps(to_jsonable(summary), indent=2, allow_nan=False)
    atomic_write_text(out / "summary.json", text)
    return summary


def summary_to_pandas(summary: dict[str, Any]) -> Any:
    """``summary.json`` (or :func:`run_paper`'s return) as a pandas DataFrame, one row per case.

    List entries become numbered columns (``overshoot_m_1`` ... ``overshoot_m_3``,
    ``peak_torque_Nm_1``, ...), the paper's figures get a ``paper_`` prefix, and
    ``frame.attrs`` holds the settings and versions. Needs the ``data`` extra.

    Parameters
    ----------
    summary : dict
        The summary.
    """
    pd = optional_import("pandas", "data")
    rows = []
    for case in summary["cases"]:
        row: dict[str, Any] = {}
        for key, value in case.items():
            if key in ("segments",):
                continue
            if key == "paper":
                for pk, pv in value.items():
                    _flatten(row, f"paper_{pk}", pv)
            elif key == "gain_peaks":
                for gk, gv in value.items():
                    row[f"gain_peak_{gk}"] = gv
            else:
                _flatten(row, key, value)
        rows.append(row)
    frame = pd.DataFrame(rows)
    frame.attrs = {k: v for k, v in summary.items() if k != "cases"}
    return frame


def _flatten(row: dict[str, Any], key: str, value: Any) -> None:
    if isinstance(value, list | tuple):
        for i, v in enumerate(value, 1):
            row[f"{key}_{i}"] = v
    else:
        row[key] = value
