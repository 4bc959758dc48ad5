"""The paper's campaign studies, ready to run (``fjmanip campaign --study ...``).

* ``paper-stiffness``: the stability boundary in k — the same stiffness on both joints,
  50–2000 N·m/rad (11 values), × the controller's gain scale (0.5, 1, 2), for
  DSAC, DMSAC, the fixed-gain composite, joint-torque feedback with passivity-based
  control and with a Cartesian impedance, exact feedback linearisation (the scale on its
  error bandwidth), DMSAC with the integral-manifold correction and De Luca's dynamic
  feedback (the scale on its error bandwidth too), all designed on the nominal plant;
* ``paper-montecarlo``: ±30 % joint stiffness and ±20 % link mass and inertia (uniform,
  seeded), the same eight controllers.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..io import atomic_write_text, ensure_directory
from ..paper.compare import number_cell
from ..paper.preset import PAPER
from ..result.figures import save_figure
from .figures import monte_carlo_curves, stability_map
from .paper_study import PaperStudy
from .runner import CampaignResult, campaign
from .space import ParameterSpace, Uniform

__all__ = ["STUDIES", "montecarlo_table", "run_study", "stiffness_table"]

_LAWS = ["dsac", "dmsac", "fixed_gain", "torque_pbc", "torque_impedance",
         "feedback_linearization", "dmsac_manifold", "dynamic_feedback_linearization"]  # fmt: skip
#: The stiffness grid, N·m/rad (both joints), the paper's nominal 500 and soft 200 in it.
_K = [50.0, 75.0, 100.0, 150.0, 200.0, 300.0, 500.0, 750.0, 1000.0, 1500.0, 2000.0]


def _stiffness(duration: float, samples: int, seed: int) -> tuple[PaperStudy, ParameterSpace]:
    grid: dict[str, list[Any]] = {
        "controller": _LAWS,
        "stiffness": _K,
        "gain_scale": [0.5, 1.0, 2.0],
    }
    return PaperStudy(duration=duration), ParameterSpace(grid=grid, seed=seed)


def _montecarlo(duration: float, samples: int, seed: int) -> tuple[PaperStudy, ParameterSpace]:
    random = {"stiffness_scale": Uniform(0.7, 1.3), "link_mass_scale": Uniform(0.8, 1.2)}
    space = ParameterSpace(grid={"controller": _LAWS}, random=random, samples=samples, seed=seed)
    return PaperStudy(duration=duration), space


#: The studies by name: (scenario, space) for (duration s, samples, seed).
STUDIES: dict[str, Callable[[float, int, int], tuple[PaperStudy, ParameterSpace]]] = {
    "paper-stiffness": _stiffness,
    "paper-montecarlo": _montecarlo,
}


def stiffness_table(result: CampaignResult) -> str:
    """Per controller and gain scale: the softest k that settles, and the error at 500 N·m/rad.

    A run counts when it neither diverged nor kept oscillating (its ``settled`` column,
    :func:`fjmanip.analysis.metrics.settled`): the RMS error of a run that oscillates
    without settling depends on the processor's rounding, so the table says so instead
    of printing it.

    Parameters
    ----------
    result : CampaignResult
        The ``paper-stiffness`` campaign.
    """
    rows = [
        "| controller | gain scale | settles for k ≥ (N·m/rad) | runs that do not settle "
        "(diverge or keep oscillating) | RMS path error at k = 500 (m) |",
        "|---|---|---|---|---|",
    ]

    def good(r: dict[str, Any]) -> bool:
        return bool(r["status"] == "ok" and r.get("settled") == "yes")

    for law in dict.fromkeys(r["controller"] for r in result.rows):
        for g in sorted({r["gain_scale"] for r in result.rows}):
            mine = [r for r in result.rows if r["controller"] == law and r["gain_scale"] == g]
            sel = sorted(mine, key=lambda r: r["stiffness"])
            settled_from = None
            for r in reversed(sel):  # the softest k from which every stiffer run settles
                if not good(r):
                    break
                settled_from = r["stiffness"]
            nominal = [r for r in sel if r["stiffness"] == PAPER.k_nominal]
            if nominal and good(nominal[0]):
                rms = number_cell(nominal[0]["rms_error"], 3)
            else:  # diverged or oscillating: which of the two is not reproducible either
                rms = "does not settle" if nominal else number_cell(None, 3)
            # one count: a run that keeps oscillating may or may not cross the divergence
            # limit before the end depending on the processor's rounding (seen: 2 against 1
            # of 11 with another instruction set), so only their sum is reproducible
            bad = sum(not good(r) for r in sel)
            lo = "none" if settled_from is None else f"{settled_from:.0f}"
            rows.append(f"| {law} | {g:g} | {lo} | {bad}/{len(sel)} | {rms} |")
    return "\n".join(rows)


def montecarlo_table(result: CampaignResult) -> str:
    """Per controller: runs that settled, and the median, 90th percentile and worst RMS error.

    The error statistics are over the runs that neither diverged nor kept oscillating
    (:func:`fjmanip.analysis.metrics.settled`); the others are one count, as in
    :func:`stiffness_table`.

    Parameters
    ----------
    result : CampaignResult
        The ``paper-montecarlo`` campaign.
    """
    rows = [
        "| controller | runs that settle | median RMS path error (m) "
        "| 90th percentile (m) | worst (m) |",
        "|---|---|---|---|---|",
    ]
    for law in dict.fromkeys(r["controller"] for r in result.rows):
        sel = [r for r in result.rows if r["controller"] == law]
        good = [r for r in sel if r["status"] == "ok" and r.get("settled") == "yes"]
        ok = np.array([r["rms_error"] for r in good], float)
        q = np.quantile(ok, [0.5, 0.9]) if ok.size else [np.nan, np.nan]
        worst = ok.max() if ok.size else np.nan
        cells = [law, f"{ok.size}/{len(sel)}"]
        cells += [number_cell(v, 3) for v in (q[0], q[1], worst)]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def run_study(
    name: str,
    out: str | Path | None,
    *,
    duration: float | None = None,
    samples: int = 30,
    seed: int = 0,
    figures: bool = True,
    **campaign_kwargs: Any,
) -> tuple[CampaignResult, str]:
    """Run one of :data:`STUDIES`; write its table, figures and summary (``summary.md``).

    Parameters
    ----------
    name : str
        The study.
    out : str or pathlib.Path or None
        Its folder (resumed if it holds the same campaign); ``None`` keeps nothing.
    duration : float, optional
        Run length, s (the paper's 60 s).
    samples : int, optional
        Monte-Carlo samples per controller.
    seed : int, optional
        The campaign's seed.
    figures : bool, optional
        Write the PNG figures.
    **campaign_kwargs
        Passed to :func:`~fjmanip.campaign.campaign` (``executor``, ``workers``,
        ``scheduler``, ``keep_results``, ``progress``).
    """
    if name not in STUDIES:
        raise ParameterError("study", name, f"one of {', '.join(STUDIES)}")
    scenario, space = STUDIES[name](PAPER.duration if duration is None else duration, samples, seed)
    result = campaign(scenario, space, out, **campaign_kwargs)
    if name == "paper-stiffness":
        table = stiffness_table(result)
        figs = {"map": stability_map(result, "stiffness", "gain_scale")}
        one = CampaignResult([r for r in result.rows if r["gain_scale"] == 1.0], result.columns,
                             0, 0, 0.0)  # fmt: skip
        figs["boundary"] = stability_map(one, "stiffness")
    else:
        table = montecarlo_table(result)
        figs = {p: monte_carlo_curves(result, p) for p in ("stiffness_scale", "link_mass_scale")}
    if out is not None:
        folder = ensure_directory(out)
        atomic_write_text(folder / "summary.md", table + "\n")
        if figures:
            for key, fig in figs.items():
                save_figure(fig, folder / f"{name}_{key}.png")
    return result, table
