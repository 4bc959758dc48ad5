"""Loading an arm's link model: a URDF path, a bundled name or an example-robot-data name.

Joints can be locked (Pinocchio's reduced model) to make an arm square for a given
output; the user's Pinocchio model is copied, never mutated.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeAlias

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..errors import JointNotFoundError, ParameterError
from .link_model import LinkModel
from .resources import (
    bundled_end_effector,
    bundled_robot_names,
    bundled_urdf_path,
    example_robot_urdf_path,
)
from .tree import chain_tip, find_frame, joints_between, leaf_joints
from .urdf_file import load_urdf

__all__ = ["RobotSource", "as_link_model", "build_model", "load_robot"]

RobotSource: TypeAlias = "str | Path | pin.Model"


def build_model(source: str | Path) -> pin.Model:
    """The Pinocchio model of a URDF file, or of a bundled or example-robot-data name.

    As the file has it: no joint locked, no joint converted (``fjmanip robots``).

    Parameters
    ----------
    source : str or pathlib.Path
        A ``.urdf`` path or a robot name.
    """
    text = str(source)
    if text.endswith(".urdf") or Path(text).is_file():
        return load_urdf(Path(text))[0]
    if text in bundled_robot_names():
        return load_urdf(bundled_urdf_path(text))[0]
    return load_urdf(example_robot_urdf_path(text)[0])[0]


def load_robot(
    source: RobotSource,
    *,
    end_effector: str | None = None,
    actuated_joints: Sequence[str] | None = None,
    lock: Sequence[str] = (),
    chain: str | tuple[str, str] | None = None,
    locked_configuration: dict[str, float] | None = None,
    gravity: bool | ArrayLike = False,
) -> LinkModel:
    """Load an arm's link model, or an arm of a larger robot.

    Parameters
    ----------
    source : str, pathlib.Path or pinocchio.Model
        A path to a ``.urdf`` file; the name of a bundled robot (``"paper_two_link"``,
        ...); the name of an ``example-robot-data`` robot (``"ur5"``, ``"talos"``, see
        :func:`fjmanip.robot.resources.example_robot_catalog`); or a Pinocchio model (copied).
    end_effector : str, optional
        End-effector frame; by default the robot's registered one when the kept chain
        still ends there, else the tip of the kept chain
        (:func:`fjmanip.robot.tree.chain_tip`), else the model's last frame. A name
        several frames share means the link (:func:`~fjmanip.robot.tree.find_frame`).
    actuated_joints : sequence of str, optional
        The joints to keep (names, or shell patterns such as ``"arm_left_*"``); all
        others are locked at ``locked_configuration`` (or at the neutral configuration).
        Defaults to all joints except the robot's default locked ones (e.g. the Panda's
        fingers). ``--keep`` on the command line.
    lock : sequence of str, optional
        Joints to lock besides (names or shell patterns). ``--lock``.
    chain : str or (str, str), optional
        ``"BASE:TIP"``: keep only the joints between the frame BASE (a link) and the frame
        TIP below it (:func:`fjmanip.robot.tree.joints_between`); TIP is then the
        default end effector. ``--chain``.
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
    ParameterError
        A chain whose tip is not below its base, or a selection that keeps no joint.
    """
    default_locked: tuple[str, ...] = ()
    user_ee = end_effector
    name = ""
    urdf: Path | None = None
    mimics: dict[str, str] = {}
    if isinstance(source, pin.Model):
        model = source
        name = source.name
    else:
        text = str(source)
        path = Path(text)
        if text.endswith(".urdf") or path.is_file():
            model, mimics = load_urdf(path)
            name, urdf = path.stem, path
        elif text in bundled_robot_names():
            urdf = bundled_urdf_path(text)
            model, mimics = load_urdf(urdf)
            name = text
            end_effector = end_effector or bundled_end_effector(text)
        else:  # an example-robot-data robot (raises with the known names otherwise)
            p, spec = example_robot_urdf_path(text)
            model, mimics = load_urdf(p)
            urdf = p
            name = text
            end_effector = end_effector or spec.end_effector or None
            default_locked = spec.locked_joints
    all_joints = [str(nm) for nm in model.names[1:]]
    registered = None if user_ee is not None else end_effector
    tip: str | None = None
    if chain is not None:
        base, tip = _chain_spec(chain)
        keep = joints_between(model, base, tip)
    elif actuated_joints is not None:
        keep = _match(actuated_joints, all_joints, "keep")
    else:
        keep = [j for j in all_joints if j not in default_locked]
    dropped = set(_match(lock, all_joints, "lock")) if lock else set()
    keep = [j for j in keep if j not in dropped]
    explicit = chain is not None or actuated_joints is not None
    if explicit:
        coupled = [j for j in keep if j in mimics]
        if coupled:
            raise ParameterError(
                "joints", coupled,
                "independent joints: in the URDF "
                + ", ".join(f"{j} mimics {mimics[j]}" for j in coupled)
                + "; fjmanip drives every kept joint on its own, so lock these (--lock "
                f"{','.join(coupled)}) or keep other joints (--keep)",
            )  # fmt: skip
    else:  # by default a mimic joint (a gripper's coupled finger) is locked, as grippers are
        keep = [j for j in keep if j not in mimics]
    if not keep:
        raise ParameterError(
            "joints", list(lock), "a selection that keeps at least one joint (--keep, --lock)"
        )
    locked = [j for j in all_joints if j not in keep]
    qref = np.array(pin.neutral(model))
    chosen = chain is not None or actuated_joints is not None or bool(lock)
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
        model = _unambiguous_joint_frames(model, locked)
        ids = [model.getJointId(_locked_name(model, j)) for j in locked]
        model = pin.buildReducedModel(model, ids, qref)
    if user_ee is not None:
        end_effector = user_ee
    elif tip is not None:
        end_effector = tip
    elif registered is not None and (not chosen or _ends_chain(model, registered)):
        end_effector = registered
    else:  # the tip of the kept chain, or (a tree) LinkModel's last frame
        end_effector = chain_tip(model)
    link = LinkModel(model, end_effector=end_effector, gravity=gravity, name=name)
    if urdf is not None:
        link.source = {"urdf": str(urdf), "locked": locked, "reference": qref.tolist()}
    return link


def _chain_spec(chain: str | tuple[str, str]) -> tuple[str, str]:
    if isinstance(chain, str):
        base, sep, tip = chain.partition(":")
    else:
        base, tip = chain
        sep = ":"
    if not sep or not base or not tip:
        raise ParameterError("chain", chain, "BASE_LINK:TIP_FRAME (--chain), e.g. 'base:tool0'")
    return base, tip


def _match(patterns: Sequence[str], names: list[str], option: str) -> list[str]:
    """Joint names matching names or shell patterns, in model order; unknown ones refused."""
    if isinstance(patterns, str):
        patterns = [patterns]
    hits: set[str] = set()
    for p in patterns:
        found = [n for n in names if fnmatch.fnmatchcase(n, p)]
        if not found:
            raise JointNotFoundError(p, names, option=option)
        hits.update(found)
    return [n for n in names if n in hits]


_LOCKED_SUFFIX = "#joint"


def _unambiguous_joint_frames(model: pin.Model, locked: list[str]) -> pin.Model:
    """A copy in which each locked joint whose name another frame shares is renamed.

    Pinocchio looks a locked joint's frame up by name when it reduces the model, which
    fails where a link has the joint's name; the locked joints disappear from the
    reduced model, so renaming them (and their joint frames) changes nothing else.
    """
    names = [f.name for f in model.frames]
    clash = [j for j in locked if names.count(j) > 1]
    if not clash:
        return model
    out = pin.Model(model)
    for j in clash:
        jid = out.getJointId(j)
        out.names[jid] = j + _LOCKED_SUFFIX
        for i, f in enumerate(out.frames):
            if f.name == j and f.type == pin.FrameType.JOINT and f.parentJoint == jid:
                f.name = j + _LOCKED_SUFFIX
                out.frames[i] = f
    return out


def _locked_name(model: pin.Model, joint: str) -> str:
    return joint if model.existJointName(joint) else joint + _LOCKED_SUFFIX


def _ends_chain(model: pin.Model, frame: str) -> bool:
    """Whether ``frame`` exists and is moved by a leaf joint of the (reduced) model."""
    if not any(f.name == frame for f in model.frames):
        return True  # let LinkModel report the missing frame with the list
    return int(model.frames[find_frame(model, frame)].parentJoint) in leaf_joints(model)


def as_link_model(robot: Any, **kwargs: Any) -> LinkModel:
    """Return ``robot`` if it is a :class:`LinkModel`, else :func:`load_robot` it."""
    if isinstance(robot, LinkModel):
        return robot
    return load_robot(robot, **kwargs)
