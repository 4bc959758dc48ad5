"""A task-space trajectory checked against the arm's reach before a run."""

from __future__ import annotations

import numpy as np

from ..errors import WorkspaceError
from ..outputs.base import Output
from ..outputs.task_space import TaskSpaceOutput
from ..robot.link_model import LinkModel, reach
from .trajectories import PolylineTrajectory, Trajectory

__all__ = ["check_workspace"]


def check_workspace(
    link: LinkModel, output: Output, trajectory: Trajectory, duration: float
) -> None:
    """Raise :class:`WorkspaceError` at the earliest commanded point beyond the reach.

    Parameters
    ----------
    link : LinkModel
        The arm.
    output : Output
        The output; only the position components of a task-space output are checked.
    trajectory : Trajectory
        The commanded path.
    duration : float
        The run's length, s.
    """
    if not isinstance(output, TaskSpaceOutput):
        return
    pos = [i for i, c in enumerate(output.components) if c in ("x", "y", "z")]
    if not pos:
        return
    jp = np.asarray(link.model.jointPlacements[1].translation)  # first joint, in the world
    r = reach(link)
    times = np.linspace(0.0, duration, 1001)
    if isinstance(trajectory, PolylineTrajectory):
        times = np.concatenate(
            [times, trajectory.vertex_times[trajectory.vertex_times <= duration]]
        )
    rows = [("x", "y", "z").index(output.components[i]) for i in pos]
    X = trajectory.evaluate_many(times)[0][:, pos]
    dist = np.linalg.norm(X - jp[rows], axis=1)
    outside = np.flatnonzero(dist > r)
    if outside.size:
        i = int(outside[np.argmin(times[outside])])  # the earliest offending time
        raise WorkspaceError(
            np.round(X[i], 6).tolist(),
            f"its distance from the first joint, {dist[i]:.4f} m, exceeds the reach "
            f"{r:.4f} m of {link.name!r}",
            time=float(times[i]),
            reach=r,
        )
