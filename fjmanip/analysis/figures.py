"""Figures of a run, equivalents of the paper's Figs. 3–26, written as PNG.

Uses :class:`matplotlib.figure.Figure` directly (no pyplot state), so it works headless
and from threads.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..io import atomic_write_bytes
from ..loop.trajectories import PolylineTrajectory
from ..result.result import SimulationResult

__all__ = ["plot_gains", "plot_path", "plot_torques", "save_case_figures"]


def _save(fig: Figure, path: Path) -> Path:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    atomic_write_bytes(path, lambda fh: fh.write(buf.getvalue()))
    return path


def _mark_divergence(ax: Axes, result: SimulationResult, t: np.ndarray, y: np.ndarray) -> None:
    """For a diverged run, scale the axes to the data before the last second and mark it."""
    if result.status == "ok" or result.diverged_at is None:
        return
    before = y[t < result.diverged_at - 1.0]
    if before.size:
        lim = 1.5 * float(np.abs(before).max()) or 1.0
        ax.set_ylim(-lim, lim)
    ax.axvline(
        result.diverged_at,
        color="r",
        ls=":",
        lw=1.0,
        label=f"diverged at {result.diverged_at:.2f} s",
    )


def plot_path(
    result: SimulationResult, trajectory: PolylineTrajectory | None, title: str = ""
) -> Figure:
    """Achieved end-effector path against the desired path and the ideal model's path."""
    fig = Figure(figsize=(6.4, 6.0))
    ax = fig.subplots()
    m = result.x.shape[1]
    if m >= 2:
        if trajectory is not None:
            V = trajectory.vertices
            ax.plot(V[:, 0], V[:, 1], "k--", lw=1.0, label="desired path")
        ax.plot(
            result.x_m[:, 0],
            result.x_m[:, 1],
            color="tab:green",
            lw=1.0,
            label="ideal model $x_{rm}$",
        )
        ax.plot(
            result.x[:, 0], result.x[:, 1], color="tab:blue", lw=1.2, label="end effector $x_r$"
        )
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal", adjustable="datalim")
    else:
        ax.plot(result.t, result.x[:, 0], label="$x_r$")
        ax.plot(result.t, result.x_m[:, 0], label="$x_{rm}$")
        ax.set_xlabel("time (s)")
    if result.status != "ok":
        ax.set_title(f"{title} (diverged at t = {result.diverged_at:.2f} s)")
    else:
        ax.set_title(title or "trajectory tracking")
    ax.grid(True, alpha=0.3)
    _legend(ax)
    return fig


def _legend(ax: Axes) -> None:
    """Put the legend beside the axes, never over the data.

    Also fast: matplotlib's ``loc="best"`` searches the 60 000-point lines and took over
    half of a figure's drawing time.
    """
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8)


def plot_torques(result: SimulationResult, title: str = "") -> Figure:
    """Motor torques τ_i(t)."""
    fig = Figure(figsize=(7.5, 3.8))
    ax = fig.subplots()
    for i in range(result.tau.shape[1]):
        ax.plot(result.t, result.tau[:, i], lw=0.9, label=f"$\\tau_{{{i + 1}}}$")
    _mark_divergence(ax, result, result.t, result.tau)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("torque (N·m)")
    ax.set_title(title or "control input torque")
    ax.grid(True, alpha=0.3)
    _legend(ax)
    return fig


def plot_gains(result: SimulationResult, key: str, title: str = "") -> Figure:
    """History of one adaptive gain (``"K_e"``: diagonal; ``"K_x"``/``"K_u"``: non-zero entries)."""
    log = result.controller_log[key]
    t = result.t[:: max(1, len(result.t) // max(1, log.shape[0]))][: log.shape[0]]
    fig = Figure(figsize=(7.5, 3.8))
    ax = fig.subplots()
    if log.ndim == 2:
        for i in range(log.shape[1]):
            ax.plot(t, log[:, i], lw=0.9, label=f"${key}$[{i + 1},{i + 1}]")
    else:
        m, size = log.shape[1:]
        for a in range(m):
            for i in range(a, size, m):
                ax.plot(t, log[:, a, i], lw=0.9, label=f"${key}$[{a + 1},{i + 1}]")
    _mark_divergence(ax, result, t, log.reshape(log.shape[0], -1))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("gain (SI)")
    ax.set_title(title or f"adaptation history of {key}")
    ax.grid(True, alpha=0.3)
    _legend(ax)
    return fig


def save_case_figures(
    result: SimulationResult,
    trajectory: PolylineTrajectory | None,
    out_dir: str | Path,
    prefix: str,
    title: str = "",
) -> list[Path]:
    """Write path, torque and gain figures of one run as ``{prefix}_*.png``."""
    out = Path(out_dir)
    paths = [
        _save(plot_path(result, trajectory, f"{title}: tracking"), out / f"{prefix}_path.png"),
        _save(plot_torques(result, f"{title}: torques"), out / f"{prefix}_torque.png"),
    ]
    for key in ("K_e", "K_x", "K_u"):
        if key in result.controller_log and np.asarray(result.controller_log[key]).size:
            paths.append(
                _save(plot_gains(result, key, f"{title}: {key}"), out / f"{prefix}_{key}.png")
            )
    return paths
