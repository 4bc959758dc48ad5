"""Checks of the composite design's assumptions (Secs. IV–V) for a given arm.

* **Almost strict passivity (ASP)** of the quasi-steady-state model (13)–(14) with the
  output y = α x + ẋ (Theorem 5.2): with H = M + J_m, the state-space form of eq. (30)
  gives CB = J_y H⁻¹ J_yᵀ (eq. (32), Λ⁻¹ in task space), which must be symmetric positive
  definite, and the zero dynamics' matrix A_z = N A M = −α I (eqs. (33)–(34)), whose
  eigenvalues must have negative real parts. CB loses definiteness where J_y does rank
  (kinematic singularities): :func:`asp_along_path` reports the Jacobian's condition
  number and warns, rather than failing, near them.
* **Boundary layer** (16) closed by the fast term (19): with the spring force
  L = k(δ)δ linearised at the current deflection (tangent stiffness k_t) and
  τ_f = K_v(q̇ − q̇_m) = −K_v k_t⁻¹ η̇, the fast model is
  η̈ = −k_t J_m⁻¹ K_v k_t⁻¹ η̇ − k_t (J_m⁻¹ + M⁻¹(q)) η, whose eigenvalues must have
  negative real parts. The time-scale separation is reported as
  ε = ω_slow / min |λ_bl| with ω_slow the ideal model's fastest natural frequency.

On a free-floating base both checks use the generalised quantities (Umetani & Yoshida):
M is the generalised inertia H* under zero momentum and J_y the generalised Jacobian J*,
at the base attitude of the state the kinematics are taken at.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from .._checks import as_finite, as_vector
from ..controllers.tuning import output_mobility
from ..errors import DimensionError, ParameterError, SingularityWarning
from ..loop.singularity import sign_changes
from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from ..robot.link_model import Kinematics

__all__ = [
    "ASPReport",
    "BoundaryLayerReport",
    "PathReport",
    "SingularityWarning",
    "asp_along_path",
    "asp_check",
    "boundary_layer",
]


@dataclass(frozen=True)
class ASPReport:
    """ASP conditions at one configuration.

    Attributes
    ----------
    cb : numpy.ndarray
        CB = J_y H⁻¹ J_yᵀ, shape (m, m).
    cb_eigenvalues : numpy.ndarray
        Eigenvalues of the symmetric part of CB, ascending, shape (m,).
    cb_symmetric : bool
        Whether CB is symmetric (to 1e-10 relative).
    zero_dynamics : numpy.ndarray
        A_z = −α I (eq. (34)), shape (m, m).
    jacobian_condition : float
        Condition number of J_y.
    jacobian_determinant : float or None
        det J_y for a square J_y (m = n), else None.
    """

    cb: NDArray[np.float64]
    cb_eigenvalues: NDArray[np.float64]
    cb_symmetric: bool
    zero_dynamics: NDArray[np.float64]
    jacobian_condition: float
    jacobian_determinant: float | None = None

    @property
    def cb_positive_definite(self) -> bool:
        """CB symmetric positive definite (smallest eigenvalue > 1e-10 × the largest)."""
        lam = self.cb_eigenvalues
        return bool(self.cb_symmetric and lam[0] > 1e-10 * abs(lam[-1]))

    @property
    def minimum_phase(self) -> bool:
        """Zero dynamics asymptotically stable."""
        return bool(np.all(np.linalg.eigvals(self.zero_dynamics).real < 0))

    @property
    def asp(self) -> bool:
        """Both ASP conditions hold (Theorem 5.1)."""
        return self.cb_positive_definite and self.minimum_phase


@dataclass(frozen=True)
class BoundaryLayerReport:
    """The fast model (16) closed by (19) at one state.

    Attributes
    ----------
    eigenvalues : numpy.ndarray
        Eigenvalues of the closed boundary-layer model, shape (2n,), 1/s.
    epsilon : float
        Time-scale separation ω_slow / min |λ|.
    sample_time : float or None
        The control period the sampled check used, s (``None``: continuous only).
    sampled_spectral_radius : float or None
        Spectral radius of the boundary layer with the fast term (19) sampled and held
        over each period (< 1: stable under sampling).
    fastest_mode : float
        max |λ| of the closed boundary layer, rad/s (compare with π/dt).
    """

    eigenvalues: NDArray[np.complex128]
    epsilon: float
    sample_time: float | None = None
    sampled_spectral_radius: float | None = None

    @property
    def fastest_mode(self) -> float:
        """Largest modulus of the closed boundary layer's eigenvalues, rad/s."""
        return float(np.max(np.abs(self.eigenvalues)))

    @property
    def continuous_stable(self) -> bool:
        """All continuous-time eigenvalues in the open left half plane."""
        return bool(np.all(self.eigenvalues.real < 0))

    @property
    def sampled_stable(self) -> bool | None:
        """Stable with the fast term sampled at ``sample_time`` (``None`` if not checked)."""
        r = self.sampled_spectral_radius
        return None if r is None else bool(r < 1.0)

    @property
    def stable(self) -> bool:
        """Continuous-time stable, and stable under sampling when a sample time was given."""
        return self.continuous_stable and self.sampled_stable is not False

    @property
    def slowest_decay(self) -> float:
        """Max Re λ (1/s): the slowest decay rate, negative when stable."""
        return float(np.max(self.eigenvalues.real))


def asp_check(
    plant: FlexibleJointPlant, output: Output, q: ArrayLike, kinematics: Kinematics | None = None
) -> ASPReport:
    """ASP conditions of the quasi-steady-state model at one configuration.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The arm: H = M + J_m (:meth:`~fjmanip.FlexibleJointPlant.rigid_inertia`; on a
        free-floating base M is the generalised inertia H*).
    output : Output
        The output y = α x + ẋ; its Jacobian gives C B = J_y H⁻¹ J_yᵀ.
    q : array_like
        Link configuration, shape (n,), rad.
    kinematics : Kinematics, optional
        What the output is evaluated on: a free-floating plant's kinematics at a state
        (:meth:`~fjmanip.FreeFloatingPlant.kinematics`, generalised Jacobian J* at that
        base attitude); :meth:`~fjmanip.FlexibleJointPlant.kinematics_at` q by default.
    """
    J, CB = output_mobility(plant, output, q, kinematics)
    sym = bool(np.allclose(CB, CB.T, rtol=1e-10, atol=1e-14 * np.abs(CB).max()))
    eig = np.asarray(np.linalg.eigvalsh(0.5 * (CB + CB.T)), float)
    m = output.dim
    det = float(np.linalg.det(J)) if J.shape[0] == J.shape[1] else None
    return ASPReport(CB, eig, sym, -output.alpha * np.eye(m), float(np.linalg.cond(J)), det)


def boundary_layer(
    plant: FlexibleJointPlant,
    q: ArrayLike,
    kv: ArrayLike,
    deflection: ArrayLike | None = None,
    *,
    omega_slow: float,
    dt: float | None = None,
) -> BoundaryLayerReport:
    """Eigenvalues of the boundary-layer model (16) with the fast term (19).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The arm.
    q : array_like
        Link configuration, shape (n,), rad.
    kv : array_like
        diag K_v, shape (n,) or scalar, N·m·s/rad.
    deflection : array_like, optional
        Spring deflection δ at which the stiffness is linearised; zero by default.
    omega_slow : float
        The slow model's fastest natural frequency, rad/s, e.g. the ideal model's
        :attr:`~fjmanip.loop.IdealModel.bandwidth`.
    dt : float, optional
        The control period, s: the fast term is then applied sampled and held (zero-order
        hold), as in a run, and the report's ``stable`` requires that sampled loop to be
        stable too (a K_v that is stable in continuous time can be unstable at 1 kHz).
    """
    n = plant.n
    qv = as_vector("q", q, n)
    kvv = as_vector("kv", kv, n)
    d = np.zeros(n) if deflection is None else as_vector("deflection", deflection, n)
    kt = np.diag(plant.motor.stiffness.tangent_stiffness(d))
    jm_inv = np.diag(1.0 / plant.motor.rotor_inertia)
    M_inv = np.linalg.inv(plant.link_inertia(qv))
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -kt @ (jm_inv + M_inv)
    B = np.vstack([np.zeros((n, n)), kt @ jm_inv])  # τ_f enters η̈ = k_t δ̈ through J_m⁻¹
    K = np.hstack([np.zeros((n, n)), -np.diag(kvv) @ np.linalg.inv(kt)])  # τ_f = −K_v δ̇
    closed = A + B @ K

    def overflow(m: NDArray[np.float64]) -> None:  # k / J overflowed: name the data
        if not np.all(np.isfinite(m)):
            rates = np.diag(kt) * (np.diag(jm_inv) + np.diag(M_inv))
            raise ParameterError(
                "stiffness", np.diag(kt).tolist(), "a value whose mode k (1/J_m + 1/M) and "
                f"its sampled transition stay finite in float64 (here k/J reaches "
                f"{np.max(np.abs(rates)):.3g} 1/s²): check the motor file's [stiffness] and "
                "[motor] rotor_inertia (--motor)",
            )  # fmt: skip

    overflow(closed)
    lam = np.asarray(np.linalg.eigvals(closed), complex)
    radius = None
    if dt is not None:
        if not (np.isfinite(dt) and dt > 0):
            raise ParameterError("dt", dt, "finite and > 0 (s)")
        aug = np.zeros((3 * n, 3 * n))  # exact zero-order hold of the open fast model
        aug[: 2 * n, : 2 * n], aug[: 2 * n, 2 * n :] = A, B
        E = scipy.linalg.expm(aug * dt)
        Phi, Gam = E[: 2 * n, : 2 * n], E[: 2 * n, 2 * n :]
        overflow(Phi + Gam @ K)
        radius = float(np.max(np.abs(np.linalg.eigvals(Phi + Gam @ K))))
    return BoundaryLayerReport(
        lam, float(omega_slow / np.min(np.abs(lam))), None if dt is None else float(dt), radius
    )


@dataclass(frozen=True)
class PathReport:
    """ASP and boundary-layer checks along a path of configurations.

    Attributes
    ----------
    cb_min_eigenvalue : numpy.ndarray
        Smallest eigenvalue of CB per configuration, shape (K,).
    jacobian_condition : numpy.ndarray
        cond(J_y) per configuration, shape (K,).
    boundary_layer_decay : numpy.ndarray
        max Re λ of the boundary layer per configuration, shape (K,), 1/s.
    epsilon : numpy.ndarray
        Time-scale separation per configuration, shape (K,).
    asp : bool
        ASP holds at every configuration, and J_y (square) does not change the sign of
        its determinant between consecutive ones.
    boundary_layer_stable : bool
        The closed boundary layer is stable at every configuration.
    crossings : tuple of int
        Indices k where det J_y changes sign between configurations k and k + 1: the path
        goes through a singularity there (ASP is lost between the samples).
    """

    cb_min_eigenvalue: NDArray[np.float64]
    jacobian_condition: NDArray[np.float64]
    boundary_layer_decay: NDArray[np.float64]
    epsilon: NDArray[np.float64]
    asp: bool
    boundary_layer_stable: bool
    crossings: tuple[int, ...] = ()

    def verdict(self) -> str:
        """One line for tables."""
        through = (
            f", J_y singular between samples {self.crossings[0]} and {self.crossings[0] + 1}"
            if self.crossings
            else ""
        )
        return (
            f"ASP {'holds' if self.asp else 'FAILS'} (min eig CB "
            f"{self.cb_min_eigenvalue.min():.3g}, max cond J {self.jacobian_condition.max():.3g}"
            f"{through}); boundary layer {'stable' if self.boundary_layer_stable else 'UNSTABLE'} "
            f"(eps up to {self.epsilon.max():.2f})"
        )


def asp_along_path(
    plant: FlexibleJointPlant,
    output: Output,
    qs: ArrayLike,
    kv: ArrayLike,
    *,
    omega_slow: float,
    condition_warning: float = 1e3,
    dt: float | None = None,
    kinematics: Sequence[Kinematics] | None = None,
) -> PathReport:
    """Run :func:`asp_check` and :func:`boundary_layer` at each row of ``qs``.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The arm.
    output : Output
        The output whose Jacobian enters CB.
    qs : array_like
        Configurations, shape (K, n), rad.
    kv : array_like
        diag K_v of the fast term (19), N·m·s/rad.
    omega_slow : float
        The slow model's fastest natural frequency for ε, rad/s (the ideal model's
        :attr:`~fjmanip.loop.IdealModel.bandwidth`).
    condition_warning : float, optional
        Warn with :class:`SingularityWarning` (and carry on) where cond(J_y) exceeds it.
    dt : float, optional
        The control period, s: the boundary layer is then also checked sampled.
    kinematics : sequence of Kinematics, optional
        One per row of ``qs``: what the output is evaluated on there (a free-floating
        plant's kinematics at the run's states, with the base attitude of each sample);
        see :func:`asp_check`.
    """
    Q = np.atleast_2d(as_finite("qs", qs))
    if Q.ndim != 2 or Q.shape[1] != plant.n:
        raise DimensionError("qs", f"(K, {plant.n})", Q.shape, "one configuration per row")
    as_vector("kv", kv, plant.n)
    if kinematics is not None and len(kinematics) != len(Q):
        raise DimensionError("kinematics", (len(Q),), (len(kinematics),), "one per row of qs")
    cb, cond, decay, eps, dets, ok_asp = [], [], [], [], [], True
    for k, q in enumerate(Q):
        a = asp_check(plant, output, q, None if kinematics is None else kinematics[k])
        b = boundary_layer(plant, q, kv, omega_slow=omega_slow, dt=dt)
        cb.append(a.cb_eigenvalues[0])
        cond.append(a.jacobian_condition)
        dets.append(np.nan if a.jacobian_determinant is None else a.jacobian_determinant)
        decay.append(b.slowest_decay if b.stable else max(b.slowest_decay, 0.0))
        eps.append(b.epsilon)
        ok_asp = ok_asp and a.asp
    cond_a = np.array(cond)
    if np.any(cond_a > condition_warning):
        k = int(np.argmax(cond_a))
        warnings.warn(
            f"the output Jacobian is near a singularity along the path: cond(J) = "
            f"{cond_a[k]:.3g} at sample {k} (q = {np.round(Q[k], 4).tolist()})",
            SingularityWarning,
            stacklevel=2,
        )
    decay_a = np.array(decay)
    crossings = tuple(int(k) for k in sign_changes(np.array(dets)))
    return PathReport(
        np.array(cb), cond_a, decay_a, np.array(eps), ok_asp and not crossings,
        bool(np.all(decay_a < 0)), crossings,
    )  # fmt: skip
