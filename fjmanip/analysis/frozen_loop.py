"""The whole flexible closed loop linearised with the adaptive gains frozen.

The ASP and boundary-layer checks (:mod:`fjmanip.analysis.stability`) each look at one
time scale. This check looks at both at once: the plant linearised at rest,
ż = A z + B τ (:func:`fjmanip.plant.linearization.linearize`), closed by the composite
law with its adaptive gain frozen at K_e,

    τ = −J_yᵀ K_e (α J_y δq + J_y δq̇) + K_v (δq̇ − δq̇_m)   (eqs. (19)–(24), e_y = −y),

(plus ∂g/∂q δq under gravity compensation), in continuous time and sampled with a
zero-order hold at the control period as in a run. A design whose frozen loop is
unstable at the gains it adapts to will not track; one that is stable from K_e = 0 up to
them has margin. It is a local check (one configuration, gains frozen), not a proof.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import ParameterError
from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from ..plant.linearization import linearize

__all__ = ["FrozenLoopReport", "frozen_gain_loop"]


@dataclass(frozen=True)
class FrozenLoopReport:
    """Eigenvalues of the frozen-gain closed loop.

    Attributes
    ----------
    eigenvalues : numpy.ndarray
        Continuous-time eigenvalues, shape (4n,), 1/s.
    sample_time : float or None
        Control period of the sampled check, s.
    sampled_spectral_radius : float or None
        Spectral radius of the sampled loop (< 1: stable).
    """

    eigenvalues: NDArray[np.complex128]
    sample_time: float | None
    sampled_spectral_radius: float | None

    @property
    def max_real(self) -> float:
        """Largest real part, 1/s (negative: stable in continuous time)."""
        return float(np.max(self.eigenvalues.real))

    def fast_max_real(self, above: float) -> float:
        """Largest real part among eigenvalues with |λ| > ``above`` (rad/s), 1/s.

        With K_e = 0 the slow directions are free (double eigenvalues at 0, which a
        finite-difference linearisation splits by ~1e-5): this looks past them.
        """
        lam = self.eigenvalues[np.abs(self.eigenvalues) > above]
        return float(np.max(lam.real)) if lam.size else -np.inf

    @property
    def stable(self) -> bool:
        """Stable in continuous time and, when checked, sampled.

        A slack of 1e-7 max|λ| (continuous) and 1e-9 (sampled) lets marginal modes (a
        free direction at K_e = 0) count as stable despite the finite-difference
        linearisation.
        """
        sampled = self.sampled_spectral_radius
        slack = 1e-7 * max(1.0, float(np.max(np.abs(self.eigenvalues))))
        return self.max_real < slack and (sampled is None or sampled < 1.0 + 1e-9)


def frozen_gain_loop(
    plant: FlexibleJointPlant,
    output: Output,
    q: ArrayLike,
    k_e: ArrayLike,
    kv: ArrayLike,
    *,
    qm: ArrayLike | None = None,
    tau: ArrayLike | None = None,
    gravity_compensation: bool = False,
    dt: float | None = None,
) -> FrozenLoopReport:
    """Linearise the closed loop at rest at ``q`` with K_e frozen (module docstring).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.
    output : Output
        The output y = α x + ẋ.
    q : array_like
        Link configuration, shape (n,).
    k_e : array_like
        diag K_e, shape (m,) or scalar.
    kv : array_like
        diag K_v, shape (n,) or scalar, N·m·s/rad.
    qm : array_like, optional
        Motor positions of the rest state; ``q`` (no deflection) by default.
    tau : array_like, optional
        The holding torque at rest, shape (n,); zero by default.
    gravity_compensation : bool, optional
        The law adds g(q) (:class:`~fjmanip.controllers.GravityCompensation`).
    dt : float, optional
        Control period, s, for the sampled check.
    """
    n = plant.n
    qv = as_vector("q", q, n)
    qmv = qv if qm is None else as_vector("qm", qm, n)
    K = np.diag(as_vector("k_e", k_e, output.dim))
    kvv = as_vector("kv", kv, n)
    z = np.concatenate([qv, qmv, np.zeros(2 * n)])
    A, B = linearize(plant, z, tau)
    J = output.evaluate(plant.kinematics_at(qv), qv, np.zeros(n)).jacobian
    F = np.zeros((n, 4 * n))
    F[:, :n] = -output.alpha * J.T @ K @ J
    F[:, 2 * n : 3 * n] = -J.T @ K @ J + np.diag(kvv)
    F[:, 3 * n :] = -np.diag(kvv)
    if gravity_compensation:
        h = 1e-6
        for i in range(n):
            dq = np.zeros(n)
            dq[i] = h
            g = plant.link.gravity_torque
            F[:, i] += (g(qv + dq) - g(qv - dq)) / (2 * h)
    Acl = A + B @ F
    lam = np.asarray(np.linalg.eigvals(Acl), complex)
    radius = None
    if dt is not None:
        if not (np.isfinite(dt) and dt > 0):
            raise ParameterError("dt", dt, "finite and > 0 (s)")
        aug = np.zeros((5 * n, 5 * n))
        aug[: 4 * n, : 4 * n], aug[: 4 * n, 4 * n :] = A, B
        E = scipy.linalg.expm(aug * dt)
        Phi, Gam = E[: 4 * n, : 4 * n], E[: 4 * n, 4 * n :]
        radius = float(np.max(np.abs(np.linalg.eigvals(Phi + Gam @ F))))
    return FrozenLoopReport(lam, dt, radius)
