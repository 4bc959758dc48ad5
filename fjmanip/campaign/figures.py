"""Pictures of a campaign: stability maps and Monte-Carlo curves, one panel per controller."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure

from ..errors import ParameterError
from .runner import CampaignResult

__all__ = ["monte_carlo_curves", "plot_folder", "stability_map"]


def _groups(result: CampaignResult, by: str | None) -> list[tuple[str, list[dict[str, Any]]]]:
    if by is None or by not in result.columns:
        return [("all runs", result.rows)]
    keys = list(dict.fromkeys(str(r[by]) for r in result.rows))
    return [(k, [r for r in result.rows if str(r[by]) == k]) for k in keys]


def _need(result: CampaignResult, names: Sequence[str]) -> None:
    for name in names:
        if name not in result.columns:
            raise ParameterError("column", name, f"one of {', '.join(result.columns)}")


def _log_axis(values: np.ndarray, ratio: float = 10.0) -> bool:
    v = values[np.isfinite(values) & (values > 0)]
    return v.size > 1 and v.max() / v.min() >= ratio


def stability_map(
    result: CampaignResult,
    x: str,
    y: str | None = None,
    metric: str = "rms_error",
    by: str | None = "controller",
) -> Figure:
    """Metric over one or two swept parameters, diverged runs marked, a panel per group.

    Parameters
    ----------
    result : CampaignResult
        A grid campaign.
    x : str
        The parameter on the horizontal axis.
    y : str, optional
        The parameter on the vertical axis (colour then shows ``metric``); without it,
        ``metric`` is drawn against ``x``.
    metric : str, optional
        The column to show.
    by : str, optional
        One panel per value of this column.
    """
    _need(result, [x, metric] + ([y] if y else []))
    groups = _groups(result, by)
    fig = Figure(figsize=(4.2 * len(groups) + 1.0, 3.8))
    axes = np.atleast_1d(fig.subplots(1, len(groups), sharey=True, squeeze=False)[0])
    finite = [r[metric] for r in result.rows if r["status"] == "ok" and r[metric] is not None]
    vmin, vmax = (min(finite), max(finite)) if finite else (0.0, 1.0)
    positive = bool(finite) and vmin > 0
    norm = LogNorm(vmin, vmax) if positive and vmax / vmin > 10 else Normalize(vmin, vmax)
    sc = None
    for ax, (name, rows) in zip(axes, groups, strict=True):
        ok = [r for r in rows if r["status"] == "ok"]
        bad = [r for r in rows if r["status"] != "ok"]
        xs = np.array([r[x] for r in rows], float)
        if y is None:
            order = sorted(ok, key=lambda r: r[x])
            ax.plot([r[x] for r in order], [r[metric] for r in order], "o-", ms=4)
            if bad:
                top = vmax * 1.1
                ax.plot([r[x] for r in bad], [top] * len(bad), "rx", ms=8, label="diverged")
                ax.legend(fontsize=8)
            ax.set_ylabel(metric)
        else:
            sc = ax.scatter([r[x] for r in ok], [r[y] for r in ok], c=[r[metric] for r in ok],
                            s=90, marker="s", cmap="viridis", norm=norm)  # fmt: skip
            ax.scatter([r[x] for r in bad], [r[y] for r in bad], s=60, marker="x", c="red",
                       label="diverged")  # fmt: skip
            ax.set_ylabel(y)
            ys = np.array(sorted({r[y] for r in rows}), float)
            if _log_axis(ys, 4.0):
                ax.set_yscale("log")
            if ys.size <= 8:
                ax.set_yticks(ys, [f"{v:g}" for v in ys])
                if ax.get_yscale() == "log":
                    ax.minorticks_off()
        if _log_axis(xs):
            ax.set_xscale("log")
        ax.set_xlabel(x)
        ax.set_title(str(name))
        ax.grid(True, alpha=0.3)
    if sc is not None:
        fig.colorbar(sc, ax=list(axes), label=metric + " (diverged: red ×)")
    return fig


def monte_carlo_curves(
    result: CampaignResult,
    parameter: str,
    metric: str = "rms_error",
    by: str | None = "controller",
    bins: int = 6,
) -> Figure:
    """Metric against a sampled parameter: runs, binned median and interquartile band.

    One panel per group; diverged runs are marked.

    Parameters
    ----------
    result : CampaignResult
        A Monte-Carlo campaign.
    parameter : str
        The sampled parameter on the horizontal axis.
    metric : str, optional
        The column to show.
    by : str, optional
        One panel per value of this column.
    bins : int, optional
        Bins of the median curve.
    """
    _need(result, [parameter, metric])
    groups = _groups(result, by)
    fig = Figure(figsize=(4.2 * len(groups), 3.8))
    axes = np.atleast_1d(fig.subplots(1, len(groups), sharey=True, squeeze=False)[0])
    for ax, (name, rows) in zip(axes, groups, strict=True):
        ok = [r for r in rows if r["status"] == "ok"]
        px = np.array([r[parameter] for r in ok], float)
        py = np.array([r[metric] for r in ok], float)
        ax.plot(px, py, ".", alpha=0.5, label="runs")
        if px.size >= 2 * bins:
            edges = np.quantile(px, np.linspace(0, 1, bins + 1))
            mid, med, lo, hi = [], [], [], []
            for a, b in itertools.pairwise(edges):
                sel = (px >= a) & (px <= b)
                if sel.any():
                    mid.append(px[sel].mean())
                    q = np.quantile(py[sel], [0.25, 0.5, 0.75])
                    lo.append(q[0])
                    med.append(q[1])
                    hi.append(q[2])
            ax.plot(mid, med, "k-", lw=1.5, label="median")
            ax.fill_between(mid, lo, hi, color="k", alpha=0.15, label="interquartile")
        bad = [r for r in rows if r["status"] != "ok"]
        if bad:
            top = float(np.nanmax(py)) * 1.1 if py.size else 1.0
            ax.plot(
                [r[parameter] for r in bad], [top] * len(bad), "rx", label=f"diverged ({len(bad)})"
            )
        ax.set_xlabel(parameter)
        ax.set_title(f"{name}: {len(ok)}/{len(rows)} stable")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel(metric)
    return fig


def plot_folder(
    folder: str | Path,
    path: str | Path | None = None,
    *,
    x: str | None = None,
    y: str | None = None,
    metric: str = "rms_error",
) -> Path:
    """Draw a campaign folder's rows so far, a panel per controller.

    :func:`stability_map` over one or two parameters, or :func:`monte_carlo_curves` for a
    drawn parameter alone.

    Parameters
    ----------
    folder : str or pathlib.Path
        The campaign's folder (``fjmanip campaign plot DIR``).
    path : str or pathlib.Path, optional
        The PNG to write; ``FOLDER/plot_METRIC_X[_Y].png`` by default.
    x, y : str, optional
        The parameters across and up; ``x`` defaults to the first varied one.
    metric : str, optional
        The column shown.

    Raises
    ------
    ParameterError
        A name that is not one of the table's columns (``--x``, ``--y``, ``--metric``).
    """
    from ..result.figures import save_figure
    from .store import open_store

    store, meta = open_store(Path(folder))
    with store:
        rows = list(store.rows())
        columns = store.columns
    space = meta.get("space", {})
    varied = [k for k in [*space.get("grid", {}), *space.get("random", {})] if k != "controller"]
    x = x or (varied[0] if varied else None)
    if x is None:
        raise ParameterError("--x", None, "a parameter to plot against (the study varies none)")
    for option, name in (("--x", x), ("--y", y), ("--metric", metric)):
        if name is not None and name not in columns:
            raise ParameterError(option, name, f"one of the table's columns: {', '.join(columns)}")
    result = CampaignResult(rows, columns, 0, 0, 0.0, None, meta)
    drawn = x in space.get("random", {}) and y is None
    fig = monte_carlo_curves(result, x, metric) if drawn else stability_map(result, x, y, metric)
    target = Path(path) if path else Path(folder) / f"plot_{metric}_{x}{'_' + y if y else ''}.png"
    save_figure(fig, target)
    return target
