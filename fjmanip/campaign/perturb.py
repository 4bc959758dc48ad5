"""Perturbing a nominal plant by a campaign point: the true plant of one run.

Shared by the scenarios: a parameter ``NAME`` sets or scales every joint's value and
``NAME[i]`` joint i's alone (joints numbered from 0, in the arm's order).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..motor.layer import MotorLayer
from ..robot.link_model import LinkModel

__all__ = ["PER_JOINT", "per_joint", "perturbed_motor", "scaled_gains", "scaled_link", "varies"]


#: The parameters that may also be set for one joint, ``name[i]``.
PER_JOINT = (
    "stiffness",
    "stiffness_scale",
    "rotor_inertia_scale",
    "damping",
    "backlash",
    "friction_scale",
    "motor_friction_scale",
)


def varies(point: Mapping[str, Any], name: str) -> bool:
    """Whether ``point`` sets ``name`` for all joints or for one (``name[i]``)."""
    return name in point or any(k.startswith(name + "[") for k in point)


def per_joint(
    point: Mapping[str, Any], name: str, base: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``base`` (one entry per joint), replaced by ``point[name]`` and ``point[name[i]]``.

    Parameters
    ----------
    point : mapping
        The run's parameters.
    name : str
        The parameter.
    base : numpy.ndarray
        The nominal values, shape (n,).
    """
    out = np.array(base, dtype=float)
    if name in point:
        out[:] = float(point[name])
    for i in range(len(out)):
        if f"{name}[{i}]" in point:
            out[i] = float(point[f"{name}[{i}]"])
    return out


def scaled_link(link: LinkModel, s: float) -> LinkModel:
    """A copy of ``link`` with every body's mass and rotational inertia times ``s``.

    The centres of mass stay; the user's Pinocchio model is not touched.
    """
    model = pin.Model(link.model)
    for j in range(1, model.njoints):
        Y = model.inertias[j]
        model.inertias[j] = pin.Inertia(Y.mass * s, np.array(Y.lever), np.array(Y.inertia) * s)
    return LinkModel(model, link.end_effector, link.gravity, link.name)


def perturbed_motor(motor: MotorLayer, point: Mapping[str, Any]) -> MotorLayer:
    """The motor layer of one run: the drive parameters a point sets, the rest nominal.

    ``stiffness_scale`` scales each spring (any stiffness model), ``rotor_inertia_scale``
    each J_m, ``damping`` sets the transmission damping (N·m·s/rad), ``backlash`` the
    dead zone's half-width (rad), ``friction_scale`` and ``motor_friction_scale`` scale the
    link- and motor-side friction's torque levels (:meth:`~fjmanip.motor.friction.
    FrictionModel.scaled`); each also per joint (``stiffness_scale[1]``).

    Parameters
    ----------
    motor : MotorLayer
        The nominal layer.
    point : mapping
        The run's parameters.
    """
    n = len(motor.rotor_inertia)
    changes: dict[str, Any] = {}
    if varies(point, "stiffness_scale"):
        changes["stiffness"] = motor.stiffness.scaled(
            per_joint(point, "stiffness_scale", np.ones(n))
        )
    if varies(point, "rotor_inertia_scale"):
        changes["rotor_inertia"] = motor.rotor_inertia * per_joint(
            point, "rotor_inertia_scale", np.ones(n)
        )
    for name in ("damping", "backlash"):
        if varies(point, name):
            changes[name] = per_joint(point, name, np.asarray(getattr(motor, name), float))
    for name, side in (("friction_scale", "friction"), ("motor_friction_scale", "motor_friction")):
        if varies(point, name):
            changes[side] = getattr(motor, side).scaled(per_joint(point, name, np.ones(n)))
    return motor.replace(**changes) if changes else motor


def scaled_gains(gains: Any, gamma_scale: float = 1.0, kv_scale: float = 1.0) -> Any:
    """A DSAC/DMSAC gains dataclass with its adaptation rates (``gamma*``) and K_v scaled.

    Parameters
    ----------
    gains : DSACGains or DMSACGains
        The designed gains.
    gamma_scale, kv_scale : float, optional
        Factors on every ``gamma*`` field and on ``kv``.
    """
    values = {f.name: np.asarray(getattr(gains, f.name)) for f in dataclasses.fields(gains)}
    for key in values:
        values[key] = values[key] * (
            kv_scale if key == "kv" else gamma_scale if key.startswith("gamma") else 1.0
        )
    return type(gains)(**values)
