"""Bundled flexible arms: a link model plus the motor layer stored beside its URDF.

Each arm known here has ``urdf/<name>.motor.toml`` (format of :mod:`fjmanip.motor.config`, plus
a ``joints`` list naming the joint of each entry, so that locking joints keeps the right
entries). The paper's arm is built by :mod:`fjmanip.paper` instead.
"""

from __future__ import annotations

import importlib.resources
import sys
from collections.abc import Sequence
from typing import Any

from ..errors import JointNotFoundError, RobotLoadError
from ..motor.config import motor_layer_from_dict
from ..robot.link_model import LinkModel
from ..robot.loading import load_robot
from .base import FlexibleJointPlant

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["arm_names", "flexible_arm", "motor_config"]


def arm_names() -> list[str]:
    """Arms with a bundled motor layer."""
    root = importlib.resources.files("fjmanip.urdf")
    return sorted(
        p.name[: -len(".motor.toml")] for p in root.iterdir() if p.name.endswith(".motor.toml")
    )


def motor_config(name: str) -> dict[str, Any]:
    """The parsed ``<name>.motor.toml``."""
    p = importlib.resources.files("fjmanip.urdf") / f"{name}.motor.toml"
    if not p.is_file():
        raise RobotLoadError(name, f"no bundled motor layer; arms with one: {arm_names()}")
    return tomllib.loads(p.read_text())


def _select(cfg: dict[str, Any], joints: Sequence[str]) -> dict[str, Any]:
    names = list(cfg["motor"]["joints"])
    for j in joints:
        if j not in names:
            raise JointNotFoundError(j, names)
    idx = [names.index(j) for j in joints]
    out = {k: dict(v) for k, v in cfg.items()}
    for table in ("motor", "stiffness", "friction"):
        for key, val in list(out.get(table, {}).items()):
            if isinstance(val, list) and len(val) == len(names) and key != "joints":
                out[table][key] = [val[i] for i in idx]
    out["motor"].pop("joints")
    return out


def flexible_arm(
    name: str,
    *,
    actuated_joints: Sequence[str] | None = None,
    link: LinkModel | None = None,
    **load_kwargs: Any,
) -> FlexibleJointPlant:
    """A :class:`FlexibleJointPlant` for a bundled arm (``arm_names()``).

    Parameters
    ----------
    name : str
        ``"planar_three_link"``, ``"ur5"``, ``"panda"``.
    actuated_joints : sequence of str, optional
        Joints to keep (the others locked), as in :func:`fjmanip.load_robot`.
    link : LinkModel, optional
        An already loaded link model of that arm.
    **load_kwargs
        Passed to :func:`fjmanip.load_robot` (``end_effector``, ``gravity``, ...).
    """
    cfg = motor_config(name)
    if link is None:
        link = load_robot(name, actuated_joints=actuated_joints, **load_kwargs)
    motor = motor_layer_from_dict(_select(cfg, link.joint_names))
    return FlexibleJointPlant(link, motor, name=name)
