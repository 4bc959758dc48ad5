"""Baseline controllers for the paper's robustness claim (end of Sec. V), any square arm.

Each is a :class:`~fjmanip.controllers.Controller` with a design rule that uses only the
nominal plant, the output and the ideal model, applied the same way on every arm:

* :class:`FixedGainComposite` — the paper's structure τ = J_yᵀ(K_e e_y + K_x x_m + K_u u_m)
  + K_v(q̇ − q̇_m), eqs. (19)–(24), with *constant* gains: the "fixed-gain model-free
  controller". Design: the gains a nominal adaptive run settles to
  (:meth:`FixedGainComposite.frozen_from`).
* :class:`MotorPDGravity` — motor-side PD with gravity compensation (Tomei, "A simple
  PD controller for robots with elastic joints", IEEE TAC 36(10), 1991):
  τ = K_p(q_md − q_m) + K_d(q̇_d − q̇_m) + g(q_d), q_md = q_d + K⁻¹ g(q_d), the industrial
  default. Design: per-joint K_p = H_ii ω_c², K_d = 2 ζ_c H_ii ω_c.
* :class:`ModelBasedComposite` — Spong's composite control ("Modeling and control of
  elastic joint robots", ASME JDSMC 109, 1987): rigid computed torque on the *nominal*
  model, τ_s = H(q) v + C(q, q̇) q̇ + g(q) with H = M + J_m (13)–(14), plus the fast term
  τ_f = K_v(q̇ − q̇_m) (19): the model-based reference whose model is wrong off-nominal.
  Design: v tracks the ideal model with error poles at −ω_c (K_p = ω_c², K_d = 2ω_c).

The joint and task references all follow the ideal model's state x_m = [x_rm; ẋ_rm]
(second-order ideal models, n_m = 2m), as DSAC and DMSAC do through y_m; ω_c is the ideal
model's bandwidth ω_n by default.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_matrix, as_transform, as_vector
from ..errors import DimensionError, ParameterError
from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from .base import Controller, LoopDimensions, Measurement
from .compiled_law import CompiledLaw, FixedGainLaw, ModelBasedLaw, MotorPDLaw
from .reference import (
    IK_DAMPING,
    IK_MAX_ITER,
    IK_TOLERANCE,
    JointReference,
    require_second_order,
)

__all__ = [
    "IK_DAMPING",
    "IK_MAX_ITER",
    "IK_TOLERANCE",
    "JDOT_STEP",
    "FixedGainComposite",
    "GravityCompensation",
    "ModelBasedComposite",
    "MotorPDGravity",
]

#: The model-based composite's J̇_y q̇: the forward-difference step along q̇ (both engines).
JDOT_STEP = 1e-7


class FixedGainComposite(Controller):
    """τ = J_yᵀ(K_e e_y + K_x x_m + K_u u_m) + K_v(q̇ − q̇_m) with constant gains.

    With an ``output_transform`` T the gains act, as DSAC's and DMSAC's do, on the
    decoupled output y' = T y: u = Tᵀ(K_e' T e_y + K_x' T̄ x_m + K_u' T̄ u_m), where T̄
    applies T to each m-block of x_m and u_m ([x_rm; ẋ_rm] axis by axis). The law is
    linear, so both engines run it through the equivalent gains in y coordinates,
    K_e = Tᵀ K_e' T, K_x = Tᵀ K_x' T̄ and K_u = Tᵀ K_u' T̄, computed once.

    Parameters
    ----------
    K_e : array_like
        Output-error gain, shape (m,) (diagonal) or (m, m).
    kv : array_like
        diag K_v, shape (n,) or scalar, N·m·s/rad.
    K_x : array_like, optional
        Ideal-state feedforward gain, shape (m, n_m); none by default.
    K_u : array_like, optional
        Ideal-input feedforward gain, shape (m, p_m); none by default.
    sample_time : float, optional
        Control period, s.
    output_transform : array_like, optional
        The decoupling T of y' = T y the gains are given in, shape (m, m); none (the
        gains act on y) by default.
    """

    name = "fixed_gain"

    def __init__(
        self,
        K_e: ArrayLike,
        kv: ArrayLike,
        K_x: ArrayLike | None = None,
        K_u: ArrayLike | None = None,
        sample_time: float | None = None,
        output_transform: ArrayLike | None = None,
    ) -> None:
        ke = np.asarray(K_e, float)
        self.K_e = np.diag(ke) if ke.ndim == 1 else as_matrix("K_e", ke)
        self.kv = np.atleast_1d(np.asarray(kv, float))
        self.K_x = None if K_x is None else as_matrix("K_x", K_x)
        self.K_u = None if K_u is None else as_matrix("K_u", K_u)
        self.sample_time = sample_time
        self.output_transform = as_transform(output_transform)
        self._kv = self.kv
        self._gains = self._in_output_coordinates()

    def _in_output_coordinates(
        self,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, NDArray[np.float64] | None]:
        """K_e, K_x, K_u acting on y (the transform folded in; the gains as given without)."""
        T = self.output_transform
        if T is None:
            return self.K_e, self.K_x, self.K_u
        m = T.shape[0]
        if self.K_e.shape != (m, m):
            raise DimensionError("K_e", (m, m), self.K_e.shape, "match output_transform's m")

        def blocks(K: NDArray[np.float64] | None, name: str) -> NDArray[np.float64] | None:
            if K is None:
                return None
            if K.shape[0] != m or K.shape[1] % m:
                raise DimensionError(name, f"({m}, a multiple of {m})", K.shape)
            return np.asarray(T.T @ K @ np.kron(np.eye(K.shape[1] // m), T))

        return T.T @ self.K_e @ T, blocks(self.K_x, "K_x"), blocks(self.K_u, "K_u")

    @classmethod
    def frozen_from(
        cls, result: Any, fraction: float = 0.2, sample_time: float | None = None
    ) -> FixedGainComposite:
        """The gains a nominal adaptive run (DSAC or DMSAC) settled to, frozen.

        The mean of the logged total gains K = K_P + K_I over the last ``fraction`` of
        the run, and the run's K_v; a run on decoupled coordinates (its law's
        ``output_transform``) gives a baseline on the same coordinates, and a
        gravity-compensated run's inner law is the one read.

        Parameters
        ----------
        result : SimulationResult
            A finished run of :class:`~fjmanip.controllers.DSAC` or ``DMSAC``.
        fraction : float, optional
            The share of the run at its end to average over, in (0, 1].
        sample_time : float, optional
            Control period, s.
        """
        if not (0.0 < fraction <= 1.0):
            raise ParameterError("fraction", fraction, "in (0, 1]")
        if result.status != "ok":
            raise ParameterError("result", result.status, "a finished ('ok') nominal run")
        log = result.controller_log
        law = result.metadata["controller"]
        law = law.get("inner", law)  # GravityCompensation wraps the adaptive law
        if "gains" not in law or "K_e" not in log:
            raise ParameterError(
                "result", law.get("type"), "a run of DSAC or DMSAC (their gain logs)"
            )

        def tail(a: NDArray[np.float64]) -> NDArray[np.float64]:
            return np.asarray(a[-max(1, round(fraction * len(a))) :].mean(axis=0))

        return cls(
            tail(log["K_e"]),
            law["gains"]["kv"],
            tail(log["K_x"]) if "K_x" in log else None,
            tail(log["K_u"]) if "K_u" in log else None,
            sample_time,
            law.get("output_transform"),
        )

    def reset(self, dims: LoopDimensions) -> None:
        """Check the gains' shapes against the loop.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run.
        """
        m = dims.m
        K_e, K_x, K_u = self._gains
        if K_e.shape != (m, m):
            raise DimensionError("K_e", (m, m), K_e.shape)
        for name, K, cols in (("K_x", K_x, dims.n_m), ("K_u", K_u, dims.p_m)):
            if K is not None and K.shape != (m, cols):
                raise DimensionError(name, (m, cols), K.shape)
        self._kv = np.broadcast_to(self.kv, (dims.n,)).copy()

    def frozen_force(
        self,
        e_y: NDArray[np.float64],
        x_m: NDArray[np.float64],
        u_m: NDArray[np.float64],
        K_I_c: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """The force u = K_e e_y + K_x x_m + K_u u_m of eq. (21), shape (m,).

        Parameters
        ----------
        e_y : numpy.ndarray
            Output error, shape (m,).
        x_m, u_m : numpy.ndarray
            Ideal-model state and input, shapes (n_m,) and (p_m,).
        K_I_c : None
            Unused: the gains are constant (the adaptive laws' signature).
        """
        K_e, K_x, K_u = self._gains
        u = K_e @ e_y
        if K_x is not None:
            u = u + K_x @ x_m
        if K_u is not None:
            u = u + K_u @ u_m
        return np.asarray(u)

    def __call__(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """τ of eqs. (19)–(21) with constant gains."""
        u = self.frozen_force(meas.e_y, meas.x_m, meas.u_m)
        return meas.jacobian.T @ u + self._kv * (meas.dq - meas.dqm)

    def compiled_law(self) -> FixedGainLaw:
        """The law's compiled spec (after :meth:`reset`), in y coordinates."""
        K_e, K_x, K_u = self._gains
        return FixedGainLaw(kv=self._kv, K_e=K_e, K_x=K_x, K_u=K_u)

    def describe(self) -> dict[str, Any]:
        """The constant gains (as given) and the transform they act through."""
        out: dict[str, Any] = {**super().describe(), "K_e": self.K_e.tolist()}
        out["kv"] = self.kv.tolist()
        for name, K in (("K_x", self.K_x), ("K_u", self.K_u)):
            out[name] = None if K is None else K.tolist()
        T = self.output_transform
        out["output_transform"] = None if T is None else T.tolist()
        return out


class MotorPDGravity(Controller):
    """Motor-side PD with gravity compensation (Tomei 1991), tracking the ideal model.

    τ = K_p(q_d + K⁻¹ g(q_d) − q_m) + K_d(q̇_d − q̇_m) + g(q_d), where (q_d, q̇_d) are the
    joint values of the ideal model's [x_rm; ẋ_rm] (inverse kinematics of the output)
    and K the nominal tangent stiffness at zero deflection.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The nominal plant: its link model gives g(q) and the inverse kinematics, its
        springs K.
    output : Output
        The output the reference is given in.
    kp, kd : array_like
        Per-joint gains, shape (n,) or scalar, N·m/rad and N·m·s/rad.
    sample_time : float, optional
        Control period, s.
    """

    name = "motor_pd"

    def __init__(
        self,
        plant: FlexibleJointPlant,
        output: Output,
        kp: ArrayLike,
        kd: ArrayLike,
        sample_time: float | None = None,
    ) -> None:
        n = plant.n
        self.plant, self.output = plant, output
        self.kp, self.kd = as_vector("kp", kp, n), as_vector("kd", kd, n)
        self.sample_time = sample_time
        self._k = plant.motor.stiffness.tangent_stiffness(np.zeros(n))
        self._ref = JointReference(plant, output)

    @classmethod
    def design(
        cls,
        plant: FlexibleJointPlant,
        output: Output,
        q: ArrayLike,
        omega_c: float,
        zeta_c: float = 1.0,
        sample_time: float | None = None,
    ) -> MotorPDGravity:
        """K_p,i = H_ii ω_c², K_d,i = 2 ζ_c H_ii ω_c with H = M(q) + J_m (any arm).

        Parameters
        ----------
        plant : FlexibleJointPlant
            The nominal plant.
        output : Output
            The output.
        q : array_like
            The configuration H is evaluated at (e.g. the start), shape (n,), rad.
        omega_c : float
            Joint closed-loop bandwidth, rad/s (the ideal model's ω_n for a fair
            comparison).
        zeta_c : float, optional
            Closed-loop damping ratio.
        sample_time : float, optional
            Control period, s.
        """
        H = np.diag(plant.rigid_inertia(as_vector("q", q, plant.n)))
        return cls(plant, output, H * omega_c**2, 2.0 * zeta_c * H * omega_c, sample_time)

    def reset(self, dims: LoopDimensions) -> None:
        """Forget the inverse kinematics' warm start.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run (a second-order ideal model is required).
        """
        require_second_order(dims, self.name)
        self._ref.reset()

    def __call__(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """τ = K_p(q_md − q_m) + K_d(q̇_d − q̇_m) + g(q_d)."""
        q_d, dq_d = self._ref(meas)
        g = self.plant.link.gravity_torque(q_d)
        q_md = q_d + g / self._k
        return self.kp * (q_md - meas.qm) + self.kd * (dq_d - meas.dqm) + g

    def compiled_law(self) -> MotorPDLaw:
        """The law's compiled spec (after :meth:`reset`)."""
        return MotorPDLaw(kv=np.zeros(self.plant.n), nominal=self.plant.link, kp=self.kp,
                          kd=self.kd, stiffness=self._k,
                          ik=(IK_TOLERANCE, IK_DAMPING, IK_MAX_ITER))  # fmt: skip

    def native_restore(self, calls: int, K_I_c: Any, er_prev: Any) -> None:
        """Keep the inverse kinematics' warm start the compiled run ended with.

        Parameters
        ----------
        calls : int
            Controller calls made (unused).
        K_I_c : numpy.ndarray
            The last q_d, shape (n, 1) (the compiled loop's state slot).
        er_prev : Any
            ``None`` before the first call (then no warm start), else anything.
        """
        self._ref._q = None if er_prev is None else np.array(K_I_c, float).ravel()

    def describe(self) -> dict[str, Any]:
        """The gains."""
        return {**super().describe(), "kp": self.kp.tolist(), "kd": self.kd.tolist()}


class ModelBasedComposite(Controller):
    """Spong's composite control: rigid computed torque on the nominal model + fast term.

    τ = H(q) v + C(q, q̇) q̇ + g(q) + K_v(q̇ − q̇_m), H = M + J_m of the *nominal* plant,
    v = J_y⁻¹(ẍ_ref − J̇_y q̇), ẍ_ref = ẍ_rm + K_d(ẋ_rm − ẋ) + K_p(x_rm − x), tracking the
    ideal model's state (ẍ_rm from eq. (7)). J_y is the measured output Jacobian (on a
    free-floating base the generalised J*); J̇_y q̇, H, C and g come from the nominal model.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The nominal plant (its model is used, right or wrong).
    output : Output
        The output.
    ideal_model : IdealModel
        Eq. (7), second order (for ẍ_rm).
    kp, kd : float
        Error gains, 1/s² and 1/s.
    kv : array_like
        diag K_v of the fast term (19), shape (n,) or scalar, N·m·s/rad.
    sample_time : float, optional
        Control period, s.
    """

    name = "model_based"

    def __init__(
        self,
        plant: FlexibleJointPlant,
        output: Output,
        ideal_model: Any,
        kp: float,
        kd: float,
        kv: ArrayLike,
        sample_time: float | None = None,
    ) -> None:
        self.plant, self.output, self.ideal_model = plant, output, ideal_model
        self.kp, self.kd = float(kp), float(kd)
        self.kv = as_vector("kv", kv, plant.n)
        self.sample_time = sample_time
        self._jm = np.diag(plant.motor.rotor_inertia)

    @classmethod
    def design(
        cls,
        plant: FlexibleJointPlant,
        output: Output,
        ideal_model: Any,
        kv: ArrayLike,
        omega_c: float | None = None,
        sample_time: float | None = None,
    ) -> ModelBasedComposite:
        """Error poles at −ω_c (double): K_p = ω_c², K_d = 2 ω_c; ω_c = the ideal bandwidth.

        Parameters
        ----------
        plant : FlexibleJointPlant
            The nominal plant.
        output : Output
            The output.
        ideal_model : IdealModel
            Eq. (7), second order.
        kv : array_like
            The fast-term damping K_v, N·m·s/rad.
        omega_c : float, optional
            The error dynamics' bandwidth, rad/s; ``ideal_model.bandwidth`` by default.
        sample_time : float, optional
            Control period, s.
        """
        w = ideal_model.bandwidth if omega_c is None else float(omega_c)
        return cls(plant, output, ideal_model, w * w, 2.0 * w, kv, sample_time)

    def reset(self, dims: LoopDimensions) -> None:
        """Check the ideal model's form.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run (a second-order ideal model is required).
        """
        require_second_order(dims, self.name)

    def __call__(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """τ = H v + C q̇ + g + K_v(q̇ − q̇_m) on the nominal model."""
        link, m = self.plant.link, self.output.dim
        im = self.ideal_model
        x_rm, v_rm = meas.x_m[:m], meas.x_m[m : 2 * m]
        a_rm = (im.A @ meas.x_m + im.B @ meas.u_m)[m : 2 * m]
        J = meas.jacobian
        h = JDOT_STEP  # J̇_y q̇ on the nominal model, by a forward difference along q̇
        J1 = self.output.evaluate(link, meas.q, meas.dq).jacobian
        J2 = self.output.evaluate(link, meas.q + h * meas.dq, meas.dq).jacobian
        bias = (J2 - J1) @ meas.dq / h
        a_ref = a_rm + self.kd * (v_rm - meas.xdot) + self.kp * (x_rm - meas.x)
        v = np.linalg.solve(J, a_ref - bias)
        H = link.mass_matrix(meas.q) + self._jm
        tau_s = H @ v + link.nonlinear_effects(meas.q, meas.dq)
        return tau_s + self.kv * (meas.dq - meas.dqm)

    def compiled_law(self) -> ModelBasedLaw:
        """The law's compiled spec (after :meth:`reset`)."""
        m, im = self.output.dim, self.ideal_model
        return ModelBasedLaw(kv=self.kv, nominal=self.plant.link, kp=self.kp, kd=self.kd,
                             rotor_inertia=np.diag(self._jm), A=im.A[m : 2 * m],
                             B=im.B[m : 2 * m], jdot_step=JDOT_STEP)  # fmt: skip

    def describe(self) -> dict[str, Any]:
        """The gains and the model's origin."""
        return {
            **super().describe(),
            "kp": self.kp,
            "kd": self.kd,
            "kv": self.kv.tolist(),
            "model": self.plant.describe(),
        }


class GravityCompensation(Controller):
    """Adds the nominal gravity torque g(q) to any controller: τ = τ_inner + g(q).

    Model-based (the nominal link model's g from Pinocchio's RNEA) and off by default: the
    paper's arm is a space robot without gravity. At rest the link equation gives
    L(δ) = g(q), so the springs hold the static deflection δ = K⁻¹ g(q) and the motors
    settle at q + K⁻¹ g(q) by themselves; the inner law (DSAC, DMSAC, a baseline or any
    callable) then only tracks, on a ground arm as in space.

    Parameters
    ----------
    inner : Controller
        The control law to compensate.
    plant : FlexibleJointPlant
        The nominal plant (its link model, gravity on, gives g).
    """

    name = "gravity_compensated"

    def __init__(self, inner: Controller, plant: FlexibleJointPlant) -> None:
        if not isinstance(inner, Controller):
            raise ParameterError("inner", inner, "a Controller")
        self.inner, self.plant = inner, plant
        self.sample_time = inner.sample_time
        self.name = f"{inner.name}+gravity"

    def reset(self, dims: LoopDimensions) -> None:
        """Reset the inner law.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run.
        """
        self.inner.reset(dims)

    def __call__(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """τ_inner + g(q) at the measured link angles."""
        return np.asarray(self.inner(t, meas), float) + self.plant.link.gravity_torque(meas.q)

    def log(self) -> dict[str, NDArray[np.float64]]:
        """The inner law's logs."""
        return self.inner.log()

    def log_bytes(self, dims: LoopDimensions) -> int:
        """The inner law's (:meth:`fjmanip.Controller.log_bytes`)."""
        return self.inner.log_bytes(dims)

    def compiled_law(self) -> CompiledLaw:
        """The inner law's compiled spec, with g(q) of this plant's link model added."""
        inner = getattr(self.inner, "compiled_law", None)
        if inner is None:
            raise ParameterError("inner", self.inner.name, "a law the compiled loop runs")
        return dataclasses.replace(inner(), gravity=self.plant.link)

    def native_restore(self, calls: int, K_I_c: Any, er_prev: Any) -> None:
        """Hand the compiled run's state to the inner law.

        Parameters
        ----------
        calls, K_I_c, er_prev : Any
            As in :meth:`fjmanip.controllers.DSAC.native_restore`.
        """
        self.inner.native_restore(calls, K_I_c, er_prev)

    def describe(self) -> dict[str, Any]:
        """The inner law, and the compensation's model."""
        return {**super().describe(), "inner": self.inner.describe(),
                "gravity": self.plant.link.gravity.tolist()}  # fmt: skip
