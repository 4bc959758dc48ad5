"""An arm study from start to table: run it, count it, draw its map (``fjmanip campaign ROBOT``).

:func:`arm_table` groups the runs by controller and by every varied grid parameter and
gives each group's RMS tracking error (in the output's units: m for positions, rad for
joints and angles), or that it diverged.
:func:`run_arm_study` runs the campaign into a folder, writes ``summary.md`` and the
stability map of the first one or two varied grid parameters.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..io import atomic_write_text, ensure_directory
from ..result.figures import save_figure
from .arm_study import ArmStudy
from .figures import stability_map
from .runner import CampaignResult, campaign
from .space import ParameterSpace

__all__ = ["arm_table", "run_arm_study"]


def _cell(v: float) -> str:
    return "—" if not np.isfinite(v) else f"{v:.3g}"


def _summary(sel: list[dict[str, Any]]) -> str:
    """One group's cell: its RMS error (median where several), or how many stayed bounded."""
    ok = [r for r in sel if r["status"] == "ok" and r.get("rms_error") is not None]
    if not ok:
        return "diverges" if len(sel) == 1 else f"0/{len(sel)} bounded"
    med = _cell(float(np.median([r["rms_error"] for r in ok])))
    return med if len(ok) == len(sel) == 1 else f"{med} ({len(ok)}/{len(sel)} bounded)"


def arm_table(result: CampaignResult) -> str:
    """The runs by controller and varied grid parameters: RMS tracking error, or divergence.

    With two varied grid parameters the second spreads across the columns; otherwise one
    row per controller and grid point. A cell gives the RMS tracking error (the median
    where the point has several random draws, with how many stayed bounded), in the
    output's units; a run that diverged says so, without its time (a diverging run's
    digits depend on the processor's rounding).

    Parameters
    ----------
    result : CampaignResult
        An arm study's result (any space).
    """
    space = result.metadata.get("space", {})
    grid = [k for k in space.get("grid", {}) if k != "controller"]
    rows = result.rows

    def label(v: Any) -> str:
        return f"{v:g}" if isinstance(v, float) else str(v)

    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in ["controller", *grid]), []).append(r)
    if len(grid) == 2:
        cols = list(dict.fromkeys(r[grid[1]] for r in rows))
        head = ["controller", grid[0], *(f"{grid[1]} = {label(c)}" for c in cols)]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for law, x in dict.fromkeys((r["controller"], r[grid[0]]) for r in rows):
            cells = [str(law), label(x), *(_summary(groups.get((law, x, c), [])) for c in cols)]
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)
    head = ["controller", *grid, "RMS tracking error"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key, sel in groups.items():
        lines.append("| " + " | ".join([*(label(v) for v in key), _summary(sel)]) + " |")
    return "\n".join(lines)


def run_arm_study(
    study: ArmStudy,
    space: ParameterSpace,
    out: str | Path | None,
    *,
    figures: bool = True,
    **campaign_kwargs: Any,
) -> tuple[CampaignResult, str]:
    """Run an arm study; write ``summary.md`` and ``map.png`` into ``out``.

    The map shows the RMS error over the first varied grid parameter (and the second, as
    colour), one panel per controller, unbounded runs marked.

    Parameters
    ----------
    study : ArmStudy
        The arm and its options.
    space : ParameterSpace
        What varies.
    out : str or pathlib.Path or None
        The folder (resumed if it holds the same campaign); ``None`` keeps nothing.
    figures : bool, optional
        Write the map.
    **campaign_kwargs
        Passed to :func:`~fjmanip.campaign.campaign`.
    """
    result = campaign(study, space, out, **campaign_kwargs)
    table = arm_table(result)
    if out is not None:
        folder = ensure_directory(out)
        atomic_write_text(folder / "summary.md", table + "\n")
        swept = [k for k in space.grid if k != "controller"]
        if figures and swept:
            y = swept[1] if len(swept) > 1 else None
            save_figure(stability_map(result, swept[0], y), folder / "map.png")
    return result, table
