"""How a free-floating base moved during a run: attitude and position relative to the start.

Computed from a result's ``base_pose`` signal (position, unit quaternion x y z w of the
spacecraft in the inertial frame); plain vectorised quaternion algebra, no model needed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError

if TYPE_CHECKING:  # the figures of a run (which SimulationResult.plot imports) use this
    from .result import SimulationResult

__all__ = ["arm_root_path", "base_attitude", "base_displacement", "base_motion", "base_summary"]


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise a × b of (N, 3) arrays (or one of them (1, 3)); np.cross's arithmetic, cheaper."""
    a, b = np.broadcast_arrays(a, b)
    out = np.empty(a.shape)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _row_norms(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """|a_i| of each row of an (N, 3) array."""
    return np.sqrt(a[:, 0] * a[:, 0] + a[:, 1] * a[:, 1] + a[:, 2] * a[:, 2])


def base_attitude(result: SimulationResult) -> NDArray[np.float64]:
    """Rotation vectors log(R_b(0)ᵀ R_b(t)) of the base, shape (N, 3), rad.

    The base's rotation since the first sample, in its initial body frame; the norm of
    a row is the attitude deviation (≤ π).

    Parameters
    ----------
    result : SimulationResult
        A free-floating run (with the ``base_pose`` signal).
    """
    quat = result.signal("base_pose")[:, 3:]
    v0, w0 = -quat[0, :3], quat[0, 3]  # conjugate of the first
    v, w = quat[:, :3], quat[:, 3]
    rel_w = w0 * w - v @ v0
    rel_v = w0 * v + w[:, None] * v0[None, :] + _cross(v0[None, :], v)
    sign = np.where(rel_w < 0.0, -1.0, 1.0)  # the short way round: angle ≤ π
    rel_w, rel_v = rel_w * sign, rel_v * sign[:, None]
    s = _row_norms(rel_v)
    angle = 2.0 * np.arctan2(s, rel_w)
    scale = np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 2.0)  # small-angle limit
    return np.asarray(rel_v * scale[:, None], float)


def base_displacement(result: SimulationResult) -> NDArray[np.float64]:
    """p_b(t) − p_b(0), the base origin's displacement in the inertial frame, (N, 3), m.

    Parameters
    ----------
    result : SimulationResult
        A free-floating run (with the ``base_pose`` signal).
    """
    p = result.signal("base_pose")[:, :3]
    return np.asarray(p - p[0], float)


def _mounting(result: SimulationResult) -> NDArray[np.float64] | None:
    """The spacecraft's mounting position from the run's metadata, (3,) m, if recorded."""
    craft = result.metadata.get("plant", {}).get("spacecraft") or {}
    mount = craft.get("mounting_position")
    return None if mount is None else np.asarray(mount, float)


def arm_root_path(result: SimulationResult) -> NDArray[np.float64]:
    """The arm's root (the mounting point) in the inertial frame, shape (N, 3), m.

    p_b + R_b p_mount, with the mounting position from the run's metadata (the
    spacecraft's ``mounting_position``); it starts at the origin.

    Parameters
    ----------
    result : SimulationResult
        A free-floating run (with the ``base_pose`` signal and the plant's metadata).
    """
    mount = _mounting(result)
    if mount is None:
        raise ParameterError(
            "result metadata", "plant.spacecraft.mounting_position missing",
            "a free-floating run's result (its metadata describes the spacecraft)",
        )  # fmt: skip
    pose = result.signal("base_pose")
    u, w = pose[:, 3:6], pose[:, 6:7]
    uv = _cross(u, mount[None, :])
    rotated = mount[None, :] + 2.0 * (w * uv + _cross(u, uv))  # R(q) p, unit quaternion
    return np.asarray(pose[:, :3] + rotated, float)


def base_motion(result: SimulationResult) -> dict[str, float]:
    """The base's reaction over a run: peak attitude deviation and position drift.

    Parameters
    ----------
    result : SimulationResult
        A free-floating run (with the ``base_pose`` signal).

    Returns
    -------
    dict
        ``attitude_deg``: max |log(R_b(0)ᵀ R_b(t))|, degrees; ``drift_m``:
        max |p_b(t) − p_b(0)|, m; ``root_drift_m`` (where the metadata has the mounting):
        the arm root's peak displacement (:func:`arm_root_path`), m.
    """
    out = {
        "attitude_deg": float(np.degrees(_row_norms(base_attitude(result)).max())),
        "drift_m": float(_row_norms(base_displacement(result)).max()),
    }
    if _mounting(result) is not None:
        root = arm_root_path(result)
        out["root_drift_m"] = float(_row_norms(root - root[0]).max())
    return out


def base_summary(result: SimulationResult) -> dict[str, Any]:
    """The base's entry of a run's summary: ``{"mode": "fixed"}`` on a fixed base.

    On a free-floating base: ``mode``, ``attitude_peak_deg``, ``drift_m``
    (:func:`base_motion`) and the ``spacecraft`` parameters from the run's metadata.

    Parameters
    ----------
    result : SimulationResult
        The run.
    """
    if "base_pose" not in result.signals or not len(result):
        return {"mode": result.metadata.get("plant", {}).get("base", "fixed")}
    motion = base_motion(result)
    return {
        "mode": "free-floating",
        "attitude_peak_deg": motion["attitude_deg"],
        "drift_m": motion["drift_m"],
        "root_drift_m": motion.get("root_drift_m"),
        "spacecraft": result.metadata.get("plant", {}).get("spacecraft"),
    }
