"""Rotor–link inertial coupling: the S matrix of eqs. (A1)–(A2) and rotor bodies.

See :mod:`fjmanip.motor.layer` for the modelling choices. This module computes them from a
:class:`~fjmanip.robot.LinkModel`'s kinematic tree.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..errors import ParameterError
from ..robot.link_model import LinkModel

__all__ = [
    "ArmIndex",
    "ancestors",
    "append_arm",
    "constant_coupling_matrix",
    "revolute_axis",
    "rotor_body_model",
]

_PARALLEL_TOL = 1e-9


def ancestors(link: LinkModel) -> list[list[int]]:
    """For each joint j (0-based), the joints whose motion moves the link carrying j.

    The link carrying rotor j is the parent body of joint j; its ancestors are the
    parent joint of j and all joints above it.
    """
    parents = link.parents
    out: list[list[int]] = []
    for j in range(link.n):
        chain: list[int] = []
        p = parents[j]
        while p >= 0:
            chain.append(p)
            p = parents[p]
        out.append(sorted(chain))
    return out


def constant_coupling_matrix(
    link: LinkModel, rotor_inertia: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The constant coupling matrix S of eqs. (A1)–(A2), shape (n, n).

    S_ij = J_mj (a_i · a_j) for every revolute ancestor i of the link carrying rotor
    j, else 0. For the paper's two-link arm, S = [[0, J_m2], [0, 0]].

    Raises
    ------
    ParameterError
        If the arm has a prismatic joint or joint axes that are not all parallel (then
        S depends on q and the Appendix form does not apply: use
        ``coupling="rotor_bodies"``).
    """
    if not link.all_revolute:
        raise ParameterError(
            "coupling",
            "constant",
            "used on arms of revolute joints only; use coupling='rotor_bodies' or 'none'",
        )
    axes = link.joint_axes_world(link.neutral())
    cross = np.abs(np.cross(axes[0], axes))
    if np.any(cross > _PARALLEL_TOL):
        bad = [link.joint_names[i] for i in np.flatnonzero(np.any(cross > _PARALLEL_TOL, 1))]
        raise ParameterError(
            "coupling",
            "constant",
            "used on arms whose joint axes are all parallel (planar arms), where S is "
            f"constant; joints {bad} are not parallel to the first. Use "
            "coupling='rotor_bodies' for exact coupled dynamics of a spatial arm",
        )
    n = link.n
    S = np.zeros((n, n))
    for j, anc in enumerate(ancestors(link)):
        for i in anc:
            S[i, j] = rotor_inertia[j] * float(np.dot(axes[i], axes[j]))
    return S


class ArmIndex(NamedTuple):
    """Where an arm copied by :func:`append_arm` sits in the new tree.

    Attributes
    ----------
    joint_ids : dict of int to int
        Joint id in the arm's model (0: its root) → joint id in the new tree.
    link_q, link_v : numpy.ndarray
        Positions of the arm's joints in the configuration and velocity vectors, (n,).
    rotor_q, rotor_v : numpy.ndarray
        Positions of the rotors, (n,); empty without rotor bodies.
    """

    joint_ids: dict[int, int]
    link_q: NDArray[np.intp]
    link_v: NDArray[np.intp]
    rotor_q: NDArray[np.intp]
    rotor_v: NDArray[np.intp]


def revolute_axis(joint: Any, name: str) -> NDArray[np.float64]:
    """The unit axis of a revolute joint model (rotor bodies need revolute joints).

    Parameters
    ----------
    joint : pinocchio.JointModel
        The joint.
    name : str
        Its name, for the error.
    """
    kind = joint.shortname()
    fixed = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
    if kind in fixed:
        return np.eye(3)[fixed[kind]]
    if kind == "JointModelRevoluteUnaligned":
        return np.array(joint.extract().axis, float)  # the generic wrapper has no axis
    raise ParameterError("coupling", "rotor_bodies", f"used on revolute joints only ({name!r})")


def append_arm(
    model: pin.Model,
    src: pin.Model,
    parent: int,
    mount: pin.SE3,
    rotor_inertia: NDArray[np.float64] | None = None,
) -> ArmIndex:
    """Copy the joints and link bodies of ``src`` into ``model`` under joint ``parent``.

    The joints on ``src``'s root are placed at ``mount`` times their placement. With
    ``rotor_inertia`` each joint j gets a rotor body first: a revolute joint with the
    same axis and placement, on the body that carries joint j, with a body of axial
    inertia J_mj (no mass, no transverse inertia: the rotor's mass is part of the link
    masses); its coordinate is the rotor angle relative to that body. The tree is built
    depth-first (each rotor just before its joint), as Pinocchio's CRBA requires
    contiguous subtrees. ``src`` is not modified; its frames are not copied.

    Parameters
    ----------
    model : pinocchio.Model
        The tree to extend (modified).
    src : pinocchio.Model
        The arm.
    parent : int
        The joint of ``model`` the arm's root is fixed to.
    mount : pinocchio.SE3
        The arm's root frame in that joint's frame.
    rotor_inertia : numpy.ndarray, optional
        J_m, shape (n,), kg·m²: add rotor bodies.
    """
    n = src.njoints - 1
    new_id = {0: parent}
    link_q, link_v = np.empty(n, np.intp), np.empty(n, np.intp)
    rotor_q = np.empty(n if rotor_inertia is not None else 0, np.intp)
    rotor_v = np.empty_like(rotor_q)
    for j in range(1, src.njoints):
        up = new_id[int(src.parents[j])]
        placement = (
            src.jointPlacements[j] if src.parents[j] != 0 else mount * src.jointPlacements[j]
        )
        if rotor_inertia is not None:
            axis = revolute_axis(src.joints[j], src.names[j])
            rid = model.addJoint(up, src.joints[j], placement, f"rotor_{src.names[j]}")
            body = pin.Inertia(0.0, np.zeros(3), rotor_inertia[j - 1] * np.outer(axis, axis))
            model.appendBodyToJoint(rid, body, pin.SE3.Identity())
            rotor_q[j - 1], rotor_v[j - 1] = model.idx_qs[rid], model.idx_vs[rid]
        jid = model.addJoint(up, src.joints[j], placement, src.names[j])
        model.appendBodyToJoint(jid, src.inertias[j], pin.SE3.Identity())
        new_id[j] = jid
        link_q[j - 1], link_v[j - 1] = model.idx_qs[jid], model.idx_vs[jid]
    return ArmIndex(new_id, link_q, link_v, rotor_q, rotor_v)


def rotor_body_model(
    link: LinkModel, rotor_inertia: NDArray[np.float64]
) -> tuple[pin.Model, NDArray[np.intp], NDArray[np.intp]]:
    """A 2n-joint Pinocchio model: the links plus one rotor body per joint.

    Rotor j is a revolute joint with the same axis and placement as link joint j,
    attached to the body that carries joint j, with a body of axial inertia J_mj
    (no mass, no transverse inertia: the rotor's mass is part of the link masses).
    Its coordinate is the rotor angle q_mj relative to that body.

    The tree is built depth-first (each rotor inserted just before its joint), as
    Pinocchio's CRBA requires contiguous subtrees (:func:`append_arm`); the returned
    index arrays give where the link and rotor coordinates sit in the augmented vectors.

    Returns
    -------
    model : pinocchio.Model
        The augmented model (nq = nv = 2n).
    link_index, rotor_index : numpy.ndarray
        Integer arrays of shape (n,): positions of q_j and q_mj in the augmented
        configuration and velocity vectors.

    Raises
    ------
    ParameterError
        If a joint is not revolute.
    """
    if not link.all_revolute:
        raise ParameterError("coupling", "rotor_bodies", "used on arms of revolute joints only")
    model = pin.Model()
    model.name = f"{link.model.name}_with_rotors"
    index = append_arm(model, link.model, 0, pin.SE3.Identity(), rotor_inertia)
    model.gravity = link.model.gravity
    return model, index.link_v, index.rotor_v
