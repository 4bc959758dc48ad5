"""A first flexible model of any arm: representative motor parameters from its own links.

No motor data at hand? :func:`representative_motor_layer` sizes each joint from the link
inertia it moves, M_ii(q) (CRBA at a reference configuration), by a documented rule:

* rotor inertia reflected to the joint, J_m,i = ρ · M_ii (ρ = 0.5 by default: geared rotors
  reflect an inertia comparable to the link's);
* joint stiffness from a target locked-rotor frequency ω_k (60 rad/s by default, well above
  the few rad/s of a typical ideal model): the joint's spring–inertia pair
  ω_k² = k_i (1/J_m,i + 1/M_ii), so k_i = ω_k² J_m,i M_ii / (J_m,i + M_ii).

Every joint then has the same elastic frequency, whatever its size, and each number can be
overridden per joint.

The coupling mode defaults to ``"none"`` (Spong's reduced model (1)–(2)): a reflected rotor
inertia of half the link's is a highly geared motor (J_m = N² J_rotor), whose inertial
coupling with the links scales with N J_rotor = J_m / N and is negligible for the gear
ratios of 50–160 of such arms. The motor layer's exact rotor bodies
(``coupling="rotor_bodies"``) model a rotor of gear ratio 1; with rotors this large they
couple the rotors to the links so strongly that the fast term (19) alone destabilises a
5-link chain (its linearisation has an eigenvalue beyond +500 1/s with K_v for a damping
ratio of 0.7, ``tests/plant/test_representative.py``). Choose them for direct-drive arms
with their real, small rotors.

The rule and its numbers go into ``MotorLayer.source`` and so into every result's
``metadata["plant"]["motor_source"]``. Representative, not measured: replace it with the
arm's own data when you have them.
"""

from __future__ import annotations

import json
from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

from .._checks import as_vector
from ..errors import JointNotFoundError, ParameterError
from ..motor.layer import CouplingMode, MotorLayer
from ..motor.stiffness import LinearStiffness
from ..robot.link_model import LinkModel

__all__ = ["DEFAULT_LOCKED_ROTOR_FREQUENCY", "DEFAULT_ROTOR_RATIO", "representative_motor_layer"]

#: Target locked-rotor frequency ω_k of every joint, rad/s.
DEFAULT_LOCKED_ROTOR_FREQUENCY = 60.0
#: Reflected rotor inertia as a share ρ of the link inertia each joint moves.
DEFAULT_ROTOR_RATIO = 0.5


def representative_motor_layer(
    link: LinkModel,
    *,
    q: ArrayLike | None = None,
    frequency: float = DEFAULT_LOCKED_ROTOR_FREQUENCY,
    rotor_ratio: float = DEFAULT_ROTOR_RATIO,
    overrides: Mapping[str, Mapping[str, float]] | None = None,
    coupling: CouplingMode = "none",
) -> MotorLayer:
    """Rotor inertias and linear joint springs sized from the arm's link inertias.

    Parameters
    ----------
    link : LinkModel
        The arm.
    q : array_like, optional
        The configuration M(q) is taken at, shape (n,); the neutral one by default.
    frequency : float, optional
        The target locked-rotor frequency ω_k, rad/s, > 0.
    rotor_ratio : float, optional
        ρ in J_m,i = ρ M_ii, > 0.
    overrides : mapping, optional
        Per joint name, ``{"rotor_inertia": ..., "stiffness": ...}`` replacing the rule's
        values for that joint (kg·m² and N·m/rad, or kg and N/m for prismatic joints).
    coupling : {"none", "constant", "rotor_bodies"}, optional
        The motor layer's coupling mode.
    """
    for name, v in (("frequency", frequency), ("rotor_ratio", rotor_ratio)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(name, v, "finite and > 0")
    qv = link.neutral() if q is None else as_vector("q", q, link.n)
    M = np.diag(link.mass_matrix(qv)).copy()
    jm = rotor_ratio * M
    k = frequency**2 * jm * M / (jm + M)
    for name, values in (overrides or {}).items():
        if name not in link.joint_names:
            raise JointNotFoundError(name, link.joint_names)
        i = link.joint_names.index(name)
        unknown = set(values) - {"rotor_inertia", "stiffness"}
        if unknown:
            raise ParameterError(
                f"overrides[{name!r}]", sorted(unknown), "rotor_inertia or stiffness"
            )
        jm[i] = float(values.get("rotor_inertia", jm[i]))
        k[i] = float(values.get("stiffness", k[i]))
    rule = {
        "rule": "J_m,i = rotor_ratio * M_ii(q); k_i = frequency^2 J_m,i M_ii / (J_m,i + M_ii)",
        "frequency_rad_s": frequency,
        "rotor_ratio": rotor_ratio,
        "q": qv.tolist(),
        "M_ii": M.tolist(),
        "rotor_inertia": jm.tolist(),
        "stiffness": k.tolist(),
        "overrides": {n: dict(v) for n, v in (overrides or {}).items()},
    }
    source = "representative motor layer " + json.dumps(rule)
    return MotorLayer(jm, LinearStiffness(k), coupling=coupling, source=source)
