"""A free base's attitude, displacement, arm-root path and summary read from a result."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from fjmanip import SimulationResult
from fjmanip.errors import ParameterError, SignalNotFoundError
from fjmanip.result.base_motion import (
    arm_root_path,
    base_attitude,
    base_displacement,
    base_motion,
    base_summary,
)


def _result(poses, mount=None):
    N = len(poses)
    craft = None if mount is None else {"mounting_position": list(mount)}
    meta = {"plant": {"base": "free-floating", "spacecraft": craft}}
    return SimulationResult({"t": np.arange(N) * 1e-3, "base_pose": np.asarray(poses)},
                            metadata=meta)  # fmt: skip


def _random_poses(rng, N):
    out = []
    for _ in range(N):
        M = pin.SE3(pin.exp3(rng.normal(size=3) * 1.2), rng.normal(size=3))
        out.append(pin.SE3ToXYZQUAT(M))
    return np.array(out)


def test_attitude_is_the_log_of_the_relative_rotation(rng):
    poses = _random_poses(rng, 50)
    poses[7, 3:] *= -1.0  # the same rotation with the other sign of the quaternion
    phi = base_attitude(_result(poses))
    R0 = pin.XYZQUATToSE3(poses[0]).rotation
    for p, f in zip(poses, phi, strict=True):
        expected = pin.log3(R0.T @ pin.XYZQUATToSE3(p).rotation)
        np.testing.assert_allclose(f, expected, atol=1e-9)
    assert np.all(np.linalg.norm(phi, axis=1) <= np.pi + 1e-12)
    np.testing.assert_array_equal(phi[0], np.zeros(3))


def test_small_rotations_keep_their_direction():
    angles = np.array([0.0, 1e-14, 1e-9, 1e-4])
    poses = [pin.SE3ToXYZQUAT(pin.SE3(pin.exp3(np.array([0.0, a, 0.0])), np.zeros(3)))
             for a in angles]  # fmt: skip
    np.testing.assert_allclose(base_attitude(_result(poses))[:, 1], angles, rtol=1e-9, atol=1e-20)


def test_displacement_root_path_and_motion(rng):
    poses = _random_poses(rng, 30)
    mount = np.array([0.5, -0.2, 0.1])
    res = _result(poses, mount)
    np.testing.assert_allclose(base_displacement(res), poses[:, :3] - poses[0, :3])
    root = arm_root_path(res)
    for p, r in zip(poses, root, strict=True):
        np.testing.assert_allclose(r, pin.XYZQUATToSE3(p).act(mount), atol=1e-12)
    motion = base_motion(res)
    assert motion["attitude_deg"] == pytest.approx(
        np.degrees(np.linalg.norm(base_attitude(res), axis=1).max()))  # fmt: skip
    assert motion["drift_m"] == pytest.approx(
        np.linalg.norm(poses[:, :3] - poses[0, :3], axis=1).max()
    )
    assert motion["root_drift_m"] == pytest.approx(np.linalg.norm(root - root[0], axis=1).max())
    summary = base_summary(res)
    assert summary["mode"] == "free-floating"
    assert summary["attitude_peak_deg"] == motion["attitude_deg"]


def test_fixed_base_results_say_so():
    fixed = SimulationResult({"t": np.zeros(3)}, metadata={"plant": {}})
    assert base_summary(fixed) == {"mode": "fixed"}
    with pytest.raises(SignalNotFoundError, match="base_pose"):
        base_motion(fixed)
    no_mount = _result(np.tile([0, 0, 0, 0, 0, 0, 1.0], (3, 1)))
    with pytest.raises(ParameterError, match="mounting_position"):
        arm_root_path(no_mount)
    assert "root_drift_m" not in base_motion(no_mount)
