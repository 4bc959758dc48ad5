"""Loading an arm's link model: a URDF path, a bundled name or an example-robot-data name.

Joints can be locked (Pinocchio's reduced model) to make an arm square for a given
output; the user's Pinocchio model is copied, never mutated.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeAlias
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..errors import JointNotFoundError, ParameterError, RobotLoadError
from .link_model import LinkModel
from .resources import (
    ERD_ROBOTS,
    bundled_end_effector,
    bundled_robot_names,
    bundled_urdf_path,
    example_robot_urdf_path,
)

__all__ = ["RobotSource", "as_link_model", "load_robot"]

RobotSource: TypeAlias = "str | Path | pin.Model"


def _parse_check(path: Path) -> None:
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as exc:
        raise RobotLoadError(str(path), f"malformed XML ({exc})") from exc
    if root.tag != "robot":
        raise RobotLoadError(str(path), f"root element is <{root.tag}>, expected <robot>")


def _build_from_urdf(path: Path) -> pin.Model:
    if not path.is_file():
        raise RobotLoadError(str(path), "no such file")
    _parse_check(path)
    try:
        return pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        raise RobotLoadError(str(path), f"Pinocchio could not build a model ({exc})") from exc


def load_robot(
    source: RobotSource,
    *,
    end_effector: str | None = None,
    actuated_joints: Sequence[str] | None = None,
    locked_configuration: dict[str, float] | None = None,
    gravity: bool | ArrayLike = False,
) -> LinkModel:
    """Load an arm's link model.

    Parameters
    ----------
    source : str, pathlib.Path or pinocchio.Model
        A path to a ``.urdf`` file; the name of a bundled robot (``"paper_two_link"``,
        ...); the name of an ``example-robot-data`` robot (``"ur5"``, ``"panda"``,
        see :data:`fjmanip.resources.ERD_ROBOTS`); or a Pinocchio model (copied).
    end_effector : str, optional
        End-effector frame; the robot's default (or the last frame) otherwise.
    actuated_joints : sequence of str, optional
        Joints to keep; all others are locked at ``locked_configuration`` (or at the
        neutral configuration). Defaults to all joints except the robot's default
        locked ones (e.g. the Panda's fingers).
    locked_configuration : dict of str to float, optional
        Positions of locked joints (rad or m); missing ones stay at neutral.
    gravity : bool or array_like, optional
        See :class:`LinkModel`. Off by default (space robot).

    Returns
    -------
    LinkModel

    Raises
    ------
    RobotLoadError
        Missing file, malformed XML, or an unknown robot name.
    JointNotFoundError, FrameNotFoundError, UnsupportedJointError
        As their names say.
    """
    default_locked: tuple[str, ...] = ()
    name = ""
    urdf: Path | None = None
    if isinstance(source, pin.Model):
        model = source
        name = source.name
    else:
        text = str(source)
        path = Path(text)
        if text.endswith(".urdf") or path.is_file() or "/" in text:
            model = _build_from_urdf(path)
            name, urdf = path.stem, path
        elif text in bundled_robot_names():
            urdf = bundled_urdf_path(text)
            model = _build_from_urdf(urdf)
            name = text
            end_effector = end_effector or bundled_end_effector(text)
        elif text in ERD_ROBOTS:
            p, spec = example_robot_urdf_path(text)
            model = _build_from_urdf(p)
            urdf = p
            name = text
            end_effector = end_effector or spec.end_effector
            default_locked = spec.locked_joints
        else:
            example_robot_urdf_path(text)  # raises with the list of known names
            raise AssertionError("unreachable")
    all_joints = [str(nm) for nm in model.names[1:]]
    if actuated_joints is None:
        keep = [j for j in all_joints if j not in default_locked]
    else:
        keep = list(actuated_joints)
        for j in keep:
            if j not in all_joints:
                raise JointNotFoundError(j, all_joints)
    locked = [j for j in all_joints if j not in keep]
    qref = np.array(pin.neutral(model))
    if locked:
        for jname, val in (locked_configuration or {}).items():
            if jname not in all_joints:
                raise JointNotFoundError(jname, all_joints)
            jid = model.getJointId(jname)
            if model.nqs[jid] != 1:
                raise ParameterError(
                    f"locked_configuration[{jname!r}]", val, "on a one-coordinate joint"
                )
            qref[model.idx_qs[jid]] = float(val)
        ids = [model.getJointId(j) for j in locked]
        model = pin.buildReducedModel(model, ids, qref)
    link = LinkModel(model, end_effector=end_effector, gravity=gravity, name=name)
    if urdf is not None:
        link.source = {"urdf": str(urdf), "locked": locked, "reference": qref.tolist()}
    return link


def as_link_model(robot: Any, **kwargs: Any) -> LinkModel:
    """Return ``robot`` if it is a :class:`LinkModel`, else :func:`load_robot` it."""
    if isinstance(robot, LinkModel):
        return robot
    return load_robot(robot, **kwargs)
