"""Gain sets sized to an arm (not the paper's): inertia-scaled adaptation rates.

The paper's gains are for its two-link arm and its Cartesian output. On another arm the
axes can differ in effective inertia by orders of magnitude (a UR5's base vs its last
wrist joint: about 4 vs 0.07 kg·m² with rotors), and one rate for all axes either leaves
the heavy axes sluggish or drives the light ones past their elastic modes. These helpers
scale each axis' rates by its effective quasi-steady-state inertia

    Λ_ii with Λ = (J_y H⁻¹ J_yᵀ)⁻¹, H = M + J_m  (eqs. (14), (31a)),

so every axis gets about the same adaptive bandwidth per unit squared error, and choose
K_v from a damping ratio of each rotor–spring oscillator, K_v,i = 2 ζ_f √(k_i J_m,i).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import ParameterError
from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from ..robot.link_model import Kinematics
from .gains import DMSACGains, DSACGains

__all__ = [
    "effective_inertia",
    "fast_damping",
    "output_mobility",
    "scaled_dmsac_gains",
    "scaled_dsac_gains",
]


def output_mobility(
    plant: FlexibleJointPlant, output: Output, q: ArrayLike, kinematics: Kinematics | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(J_y, CB = J_y H⁻¹ J_yᵀ) at q, with H = M + J_m (eqs. (31a), (32)); CB = Λ⁻¹.

    On a free-floating base J_y is the generalised Jacobian and M the generalised inertia.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The arm (:meth:`~fjmanip.FlexibleJointPlant.rigid_inertia`).
    output : Output
        The output.
    q : array_like
        Link configuration, shape (n,), rad.
    kinematics : Kinematics, optional
        What the output is evaluated on; :meth:`~fjmanip.FlexibleJointPlant.kinematics_at`
        q by default.

    Returns
    -------
    J : numpy.ndarray
        Shape (m, n).
    CB : numpy.ndarray
        Shape (m, m).
    """
    qv = as_vector("q", q, plant.n)
    kin = plant.kinematics_at(qv) if kinematics is None else kinematics
    J = output.evaluate(kin, qv, np.zeros(plant.n)).jacobian
    return J, J @ np.linalg.solve(plant.rigid_inertia(qv), J.T)


def effective_inertia(
    plant: FlexibleJointPlant, output: Output, q: ArrayLike
) -> NDArray[np.float64]:
    """Diag Λ at q, shape (m,) (kg for Cartesian positions, kg·m² for angles)."""
    return np.array(np.diag(np.linalg.inv(output_mobility(plant, output, q)[1])), dtype=float)


def fast_damping(plant: FlexibleJointPlant, zeta: float = 0.7) -> NDArray[np.float64]:
    """K_v,i = 2 ζ √(k_i J_m,i) from the stiffness at zero deflection, N·m·s/rad."""
    if not (np.isfinite(zeta) and zeta > 0):
        raise ParameterError("zeta", zeta, "finite and > 0")
    k = plant.motor.stiffness.tangent_stiffness(np.zeros(plant.n))
    return 2.0 * zeta * np.sqrt(k * plant.motor.rotor_inertia)


def scaled_dmsac_gains(
    plant: FlexibleJointPlant,
    output: Output,
    q: ArrayLike,
    rate_p: float,
    rate_i: float,
    sigma: float = 0.1,
    zeta_fast: float = 0.7,
) -> DMSACGains:
    """DMSAC gains with Γ_Pe,i = rate_p Λ_ii, Γ_Ie,i = rate_i Λ_ii, σ_e = sigma."""
    lam = effective_inertia(plant, output, q)
    return DMSACGains(rate_p * lam, rate_i * lam, sigma, fast_damping(plant, zeta_fast))


def scaled_dsac_gains(
    plant: FlexibleJointPlant,
    output: Output,
    q: ArrayLike,
    rate_p: float,
    rate_i: float,
    feedforward_p: float,
    feedforward_i: float,
    sigma: float = 0.1,
    sigma_feedforward: float = 0.5,
    zeta_fast: float = 0.7,
) -> DSACGains:
    """DSAC gains: K_e as in :func:`scaled_dmsac_gains`, K_x and K_u rates scaled the same.

    The feedforward entries of axis a (ideal-model entries a, a + m, ...) get
    feedforward_p Λ_aa and feedforward_i Λ_aa; their leakage is ``sigma_feedforward``.
    """
    lam = effective_inertia(plant, output, q)
    ff = np.tile(lam, 2)  # n_m = p_m = 2m for the second-order ideal model
    return DSACGains(
        rate_p * lam,
        rate_i * lam,
        feedforward_p * ff,
        feedforward_i * ff,
        feedforward_p * ff,
        feedforward_i * ff,
        sigma,
        sigma_feedforward,
        sigma_feedforward,
        fast_damping(plant, zeta_fast),
    )
