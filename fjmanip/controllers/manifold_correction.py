r"""The corrected composite: the paper's laws with the first integral-manifold term.

The composite design (12)–(24) stabilises the quasi-steady-state model (13) and damps the
boundary layer (16); what it drops is the first-order term of the slow (integral)
manifold (M. W. Spong, K. Khorasani, P. V. Kokotović, "An integral manifold approach to
the feedback control of flexible joint robots", IEEE J. Robotics and Automation 3(4),
1987). For the reduced model (1)–(2) with linear springs k = k₁/ε² (15) and no friction,
the spring torque L = k(q_m − q) gives q̈_m = q̈ + k⁻¹L̈, and the motor and link equations
add up, exactly, to

.. math::

    H(q)\ddot q + n(q, \dot q) = \tau - J_m k^{-1}\ddot L, \qquad H = M + J_m \quad (14),

and with the composite torque τ = τ_s + K_v(q̇ − q̇_m) = τ_s − K_v k⁻¹L̇ (12), (19),

.. math::

    H\ddot q + n = \tau_s - k^{-1}(J_m \ddot L + K_v \dot L).

The quasi-steady-state model (13) is this without the last term, which is O(ε²). On the
slow manifold the spring carries L_s = τ_s − J_m q̈_s, q̈_s = H⁻¹(τ_s − n) (the spring
torque of (13)), and the corrected slow term

.. math::

    \tau_s' = \tau_s + k^{-1}\,(J_m \ddot L_s + K_v \dot L_s)

cancels the dropped term to first order: the manifold of the corrected loop is
L = L_s + O(ε⁴), so the link motion leaves the designed quasi-steady state (13) by O(ε⁴)
where the paper's composite leaves it by O(ε²) (expanding the manifold h = h₀ + ε²h₁ + …,
h₀ = L_s and the correction makes h₁ = 0). The fast term becomes −K_v k⁻¹(L̇ − L̇_s): it
damps the boundary layer η = L − L_s (16) as before and vanishes on the manifold.

L̇_s and L̈_s are derivatives along the flow of the closed-loop quasi-steady-state model
(13), as in the reference (they must not feed the fast motion back): L_s is a function
of (q, q̇, x_m, u_m) and, for DSAC and DMSAC, of the integral gain K_I, which moves by its
own law K̇_I = diag{e rᵀ}Γ_I − σK_I (39b), (52) (the continuous law the Tustin update
integrates; K_P = diag{e rᵀ}Γ_P is evaluated at each point, :meth:`DSAC.frozen_force
<fjmanip.controllers.DSAC.frozen_force>`). With q̈_s = a(q, q̇, x_m, u_m, K_I),

* the jerk q⃛_s and K̈_I are the five-point central differences of a and K̇_I along the
  path (q ⊕ q̇s, q̇ + q̈_s s, x_m + ẋ_m s, u_m + u̇_m s, K_I + K̇_I s),
* L̇_s and L̈_s are the five-point central differences of L_s along
  (q ⊕ (q̇s + q̈_s s²/2), q̇ + q̈_s s + q⃛_s s²/2, x_m + ẋ_m s + ẍ_m s²/2,
  u_m + u̇_m s + ü_m s²/2, K_I + K̇_I s + K̈_I s²/2),

whose first two derivatives at s = 0 are the flow's, so that the differences are the
flow's derivatives to O(h⁴) (step h = :data:`CORRECTION_STEP`). The ideal model (7) gives
ẋ_m = A x_m + B u_m and ẍ_m = A ẋ_m + B u̇_m; the command u_m = [x_rd; ẋ_rd] has
u̇_m = [ẋ_rd; ẍ_rd] and ü_m = [ẍ_rd; 0], with ẍ_rd the difference of the last two
commanded rates over the control period (as
:class:`~fjmanip.controllers.FeedbackLinearization` takes it: exact on a piecewise-linear
command such as the paper's square, whose corners it sees as one sample's velocity step;
zero at the first call). Nine evaluations of the nominal model (CRBA, RNEA, the output's
kinematics) per control call.

The model is the nominal plant's: its link model, its springs' tangent stiffness at zero
deflection and its rotor inertias (the Appendix's S coupling and friction are not in the
reduced model). With gravity compensation inside (``GravityCompensation(DSAC(...))``),
τ_s includes that g(q). On a free-floating base the model stays the fixed-base arm's, as
the model-based baselines' does there.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import DimensionError, ParameterError
from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from .base import Controller, LoopDimensions, Measurement
from .baselines import FixedGainComposite, GravityCompensation
from .compiled_law import CompiledLaw, ManifoldCorrectionSpec
from .composite import CompositeAdaptiveController
from .differences import CommandRate, central_difference, command_derivatives

__all__ = ["CORRECTION_STEP", "CorrectedComposite"]

#: The step h of the five-point differences along the quasi-steady-state flow, s.
CORRECTION_STEP = 2e-3

_S = np.arange(-2, 3, dtype=float)

_SLOW_LAWS = (CompositeAdaptiveController, FixedGainComposite)


class CorrectedComposite(Controller):
    r"""A composite law (DSAC, DMSAC, fixed gains) with the integral-manifold correction.

    τ = τ_s + k⁻¹(J_m L̈_s + K_v L̇_s) + K_v(q̇ − q̇_m) (module docstring; Spong, Khorasani
    and Kokotović 1987), where τ_s + K_v(q̇ − q̇_m) is the wrapped law's own torque
    (eqs. (19)–(24)).

    Parameters
    ----------
    law : Controller
        :class:`~fjmanip.controllers.DSAC`, :class:`~fjmanip.controllers.DMSAC` or
        :class:`~fjmanip.controllers.FixedGainComposite`, or
        :class:`~fjmanip.controllers.GravityCompensation` of one of them.
    plant : FlexibleJointPlant
        The nominal plant: its link model (M, n with its gravity), its springs' tangent
        stiffness at zero deflection k and its rotor inertias J_m.
    output : Output
        The loop's output (y and J_y along the differences), bound to the arm.
    ideal_model : IdealModel
        Eq. (7); its input must be the command [x_rd; ẋ_rd] (p_m = 2m).
    step : float, optional
        The differences' step h, s.
    """

    def __init__(
        self,
        law: Controller,
        plant: FlexibleJointPlant,
        output: Output,
        ideal_model: Any,
        step: float = CORRECTION_STEP,
    ) -> None:
        slow = law.inner if isinstance(law, GravityCompensation) else law
        if not isinstance(slow, _SLOW_LAWS):
            raise ParameterError(
                "law", getattr(law, "name", type(law).__name__),
                "a composite law: DSAC, DMSAC or FixedGainComposite (optionally inside "
                "GravityCompensation)",
            )  # fmt: skip
        if not (np.isfinite(step) and step > 0):
            raise ParameterError("step", step, "a positive difference step, s")
        self.law, self.slow = law, slow
        self.plant, self.output, self.ideal_model = plant, output, ideal_model
        self.step = float(step)
        self.gravity = law.plant if isinstance(law, GravityCompensation) else None
        self.name = f"{law.name}+manifold"
        self.sample_time = law.sample_time
        n = plant.n
        self._k = np.asarray(plant.motor.stiffness.tangent_stiffness(np.zeros(n)), float)
        self._jm = np.asarray(plant.motor.rotor_inertia, float)
        self._C = np.asarray(ideal_model.C, float)
        self._command = CommandRate()
        self._log = np.zeros((0, n))
        self._calls = 0

    def reset(self, dims: LoopDimensions) -> None:
        """Reset the wrapped law; check the command's layout; forget ẋ_rd.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run.
        """
        if dims.p_m != 2 * dims.m or dims.n != self.plant.n:
            raise DimensionError(
                f"{self.name}: loop", f"p_m = 2m, n = {self.plant.n}",
                f"p_m = {dims.p_m}, m = {dims.m}, n = {dims.n}",
                "the command [x_rd; ẋ_rd] (an ideal model with p_m = 2m) on the nominal arm",
            )  # fmt: skip
        self.law.reset(dims)
        self._command.reset(self.sample_time or dims.dt)
        self._log = np.zeros((dims.samples, dims.n))
        self._calls = 0

    # ------------------------------------------------------------ quasi-steady state
    def _integral(self) -> NDArray[np.float64] | None:
        """The adaptive law's K_I where its last call left it (``None``: constant gains)."""
        slow = self.slow
        return slow.integral_gain() if isinstance(slow, CompositeAdaptiveController) else None

    def _point(
        self,
        q: NDArray[np.float64],
        dq: NDArray[np.float64],
        x_m: NDArray[np.float64],
        u_m: NDArray[np.float64],
        K_I: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]:
        """q̈_s = H⁻¹(τ_s − n) of (13), L_s = τ_s − J_m q̈_s and K̇_I at one point."""
        link = self.plant.link
        sample = self.output.evaluate(link, q, dq)
        e = self._C @ x_m - self.output.y(sample)
        tau = sample.jacobian.T @ self.slow.frozen_force(e, x_m, u_m, K_I)
        if self.gravity is not None:
            tau = tau + self.gravity.link.gravity_torque(q)
        H = link.mass_matrix(q) + np.diag(self._jm)
        a = np.linalg.solve(H, tau - link.nonlinear_effects(q, dq))
        rate = None
        if K_I is not None:
            assert isinstance(self.slow, CompositeAdaptiveController)
            rate = self.slow.integral_rate(e, x_m, u_m, K_I)
        return a, tau - self._jm * a, rate

    def manifold(
        self,
        q: NDArray[np.float64],
        dq: NDArray[np.float64],
        x_m: NDArray[np.float64],
        u_m: NDArray[np.float64],
        command_acceleration: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """L_s, L̇_s and L̈_s along the quasi-steady-state flow (module docstring).

        The adaptive law's integral gain starts where its last call left it and moves by
        its own law along the differences' paths.

        Parameters
        ----------
        q, dq : numpy.ndarray
            Link angles (rad) and rates (rad/s), shape (n,).
        x_m, u_m : numpy.ndarray
            Ideal-model state and input [x_rd; ẋ_rd], shapes (n_m,) and (2m,).
        command_acceleration : numpy.ndarray, optional
            ẍ_rd, shape (m,); zero by default.

        Returns
        -------
        tuple of numpy.ndarray
            L_s (N·m), L̇_s (N·m/s) and L̈_s (N·m/s²), each shape (n,).
        """
        im, h, link = self.ideal_model, self.step, self.plant.link
        du, ddu = command_derivatives(u_m, command_acceleration)
        dx = im.A @ x_m + im.B @ u_m
        ddx = im.A @ dx + im.B @ du
        K0 = self._integral()
        a0, L0, dK = self._point(q, dq, x_m, u_m, K0)
        a: list[NDArray[np.float64]] = []
        rates: list[NDArray[np.float64]] = []  # K̇_I along the path (adaptive laws)
        for s in _S * h:
            if s == 0.0:
                aj, rj = a0, dK
            else:
                K = None if K0 is None or dK is None else K0 + s * dK
                aj, _, rj = self._point(link.integrate(q, s * dq), dq + s * a0, x_m + s * dx,
                                        u_m + s * du, K)  # fmt: skip
            a.append(aj)
            if rj is not None:
                rates.append(rj)
        jerk = central_difference(a, h, 1)
        ddK = None if K0 is None else central_difference(rates, h, 1)
        L = []
        for s in _S * h:
            if s == 0.0:
                L.append(L0)
                continue
            K = None if K0 is None or dK is None else K0 + s * (dK + (0.5 * s) * ddK)
            point = (link.integrate(q, s * (dq + (0.5 * s) * a0)),
                     dq + s * (a0 + (0.5 * s) * jerk), x_m + s * (dx + (0.5 * s) * ddx),
                     u_m + s * (du + (0.5 * s) * ddu))  # fmt: skip
            L.append(self._point(*point, K)[1])
        return L0, central_difference(L, h, 1), central_difference(L, h, 2)

    # ------------------------------------------------------------------- law
    def __call__(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """The wrapped law's τ plus k⁻¹(J_m L̈_s + K_v L̇_s)."""
        tau = np.asarray(self.law(t, meas), float)
        acc = self._command.acceleration(meas.u_m)
        _, dL, ddL = self.manifold(meas.q, meas.dq, meas.x_m, meas.u_m, acc)
        correction = (self._jm * ddL + self.slow._kv * dL) / self._k
        if self._calls < self._log.shape[0]:
            self._log[self._calls] = correction
        self._calls += 1
        return tau + correction

    def log(self) -> dict[str, NDArray[np.float64]]:
        """The wrapped law's logs and ``correction``, k⁻¹(J_m L̈_s + K_v L̇_s) per call (n)."""
        return {**self.law.log(), "correction": self._log[: self._calls].copy()}

    def log_bytes(self, dims: LoopDimensions) -> int:
        """The wrapped law's logs and the correction's, bytes."""
        return self.law.log_bytes(dims) + 8 * dims.samples * dims.n

    def compiled_law(self) -> CompiledLaw:
        """The wrapped law's compiled spec with the correction's."""
        im, slow = self.ideal_model, self.slow
        adaptive = slow.K if isinstance(slow, CompositeAdaptiveController) else None
        spec = ManifoldCorrectionSpec(
            nominal=self.plant.link, stiffness=self._k, rotor_inertia=self._jm,
            A=np.asarray(im.A, float), B=np.asarray(im.B, float), C=self._C,
            step=self.step, period=self._command.period, log=self._log,
            gamma_i=None if adaptive is None else adaptive.gamma_i,
            sigma=None if adaptive is None else adaptive.sigma,
        )  # fmt: skip
        return dataclasses.replace(self.law.compiled_law(), correction=spec)  # type: ignore[attr-defined]

    def native_restore(self, calls: int, K_I_c: Any, er_prev: Any) -> None:
        """Hand the compiled run's state to the wrapped law; keep the call count.

        Parameters
        ----------
        calls, K_I_c, er_prev : Any
            As in :meth:`fjmanip.controllers.DSAC.native_restore`.
        """
        self._calls = int(calls)
        self.law.native_restore(calls, K_I_c, er_prev)

    def native_restore_rate(self, rate: NDArray[np.float64] | None) -> None:
        """Keep the last commanded rate ẋ_rd the compiled run ended with.

        Parameters
        ----------
        rate : numpy.ndarray or None
            Shape (m,), or ``None`` before any call.
        """
        self._command.restore(rate)

    def describe(self) -> dict[str, Any]:
        """The wrapped law, the correction's model and step."""
        return {**super().describe(), "inner": self.law.describe(), "step": self.step,
                "model": self.plant.describe()}  # fmt: skip
