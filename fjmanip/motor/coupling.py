"""Rotor–link inertial coupling: the S matrix of eqs. (A1)–(A2) and rotor bodies.

See :mod:`fjmanip.motor.layer` for the modelling choices. This module computes them from a
:class:`~fjmanip.robot.LinkModel`'s kinematic tree.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..errors import ParameterError
from ..robot.link_model import LinkModel

__all__ = ["ancestors", "constant_coupling_matrix", "rotor_body_model"]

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


def rotor_body_model(
    link: LinkModel, rotor_inertia: NDArray[np.float64]
) -> tuple[pin.Model, NDArray[np.intp], NDArray[np.intp]]:
    """A 2n-joint Pinocchio model: the links plus one rotor body per joint.

    Rotor j is a revolute joint with the same axis and placement as link joint j,
    attached to the body that carries joint j, with a body of axial inertia J_mj
    (no mass, no transverse inertia: the rotor's mass is part of the link masses).
    Its coordinate is the rotor angle q_mj relative to that body.

    The tree is built depth-first (each rotor inserted just before its joint), as
    Pinocchio's CRBA requires contiguous subtrees; the returned index arrays give
    where the link and rotor coordinates sit in the augmented vectors.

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
    src = link.model
    model = pin.Model()
    model.name = f"{src.name}_with_rotors"
    new_id = {0: 0}
    link_index = np.empty(link.n, dtype=np.intp)
    rotor_index = np.empty(link.n, dtype=np.intp)
    for j in range(1, src.njoints):
        jm = src.joints[j]
        jtype = jm.shortname()
        if jtype == "JointModelRevoluteUnaligned":
            axis = np.array(jm.extract().axis)  # the generic wrapper has no axis
            make = lambda axis=axis: pin.JointModelRevoluteUnaligned(axis)  # noqa: E731
        else:
            axis = np.eye(3)[{"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}[jtype]]
            make = {
                "JointModelRX": pin.JointModelRX,
                "JointModelRY": pin.JointModelRY,
                "JointModelRZ": pin.JointModelRZ,
            }[jtype]
        parent = new_id[int(src.parents[j])]
        placement = src.jointPlacements[j]
        rid = model.addJoint(parent, make(), placement, f"rotor_{src.names[j]}")
        inertia = pin.Inertia(0.0, np.zeros(3), rotor_inertia[j - 1] * np.outer(axis, axis))
        model.appendBodyToJoint(rid, inertia, pin.SE3.Identity())
        lid = model.addJoint(parent, make(), placement, src.names[j])
        model.appendBodyToJoint(lid, src.inertias[j], pin.SE3.Identity())
        new_id[j] = lid
        rotor_index[j - 1] = model.idx_vs[rid]
        link_index[j - 1] = model.idx_vs[lid]
    model.gravity = src.gravity
    return model, link_index, rotor_index
