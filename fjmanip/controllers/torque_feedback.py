"""Joint-torque feedback with passivity-based position control (Albu-Schäffer, Ott, Hirzinger).

The torque-controlled arms in service (DLR/KUKA LWR, iiwa, Franka) close an inner loop on
the measured joint torque τ_J and a passivity-based position loop on the motor side
(A. Albu-Schäffer, C. Ott and G. Hirzinger, "A unified passivity-based control framework
for position, torque and impedance control of flexible joint robots", IJRR 26(1), 2007;
C. Ott, "Cartesian Impedance Control of Redundant and Flexible-Joint Robots", Springer,
2008, Ch. 4). With the motor equation B θ̈ + τ_J = τ_m (θ the motor angles q_m, B = J_m):

* **Inner torque loop**: τ_m = B B_θ⁻¹ u + (I − B B_θ⁻¹)(τ_J + D_J K⁻¹ τ̇_J) turns it into
  B_θ θ̈ + τ_J = u + (B_θ B⁻¹ − I) D_J K⁻¹ τ̇_J: the rotors' apparent inertia is scaled
  from B to B_θ = β B (β ≤ 1 makes the motors lighter, the joints' vibration faster and
  better damped by the outer loop), and D_J damps the joint torque's oscillation (its
  derivative τ̇_J from the difference of two readings over the control period).
* **Outer loop**, PD on the motor angles with gravity compensated on the static
  equilibrium: u = K_θ(θ_d − θ) + D_θ(θ̇_d − θ̇) + g(q̄(θ)), where θ_d = q_d + K⁻¹g(q_d)
  and q̄(θ) solves q̄ = θ − K⁻¹ g(q̄) (the link angles the springs would hold at rest with
  the motors at θ; a fixed-point iteration, a contraction when K exceeds ∂g/∂q).

With D_J = 0, exact torque feedback and a constant θ_d (regulation), the storage function

    V = ½q̇ᵀM(q)q̇ + ½θ̇ᵀB_θθ̇ + ½(θ − q)ᵀK(θ − q) + ½(θ_d − θ)ᵀK_θ(θ_d − θ)
        + V_g(q) − V_g(q̄(θ)) − ½ g(q̄)ᵀK⁻¹g(q̄)

has V̇ = −θ̇ᵀD_θθ̇ ≤ 0 (:func:`storage_function`). Tracking adds θ̇_d to the damping term
(the reference of the ideal model, eq. (7), through the output's inverse kinematics for a
task-space output, as the motor PD does).

**As a Cartesian impedance** (:class:`TorqueFeedbackImpedance`; Ott 2008, Sec. 4.3), the
outer loop acts on the output evaluated at q̄(θ), with no inverse kinematics:
u = J̄ᵀ[K_x(x_d − x(q̄)) + D_x(ẋ_d − J̄θ̇)] + g(q̄), J̄ = J_y(q̄) ∂q̄/∂θ and
∂q̄/∂θ = (I + K⁻¹∂g/∂q)⁻¹ at q̄; for regulation its storage function has
½(x(q̄) − x_d)ᵀK_x(x(q̄) − x_d) in place of the joint PD's potential, and
V̇ = −(J̄θ̇)ᵀD_x(J̄θ̇) ≤ 0.

τ_J is the loop's joint-torque measurement (``Measurement.tau_j``: the transmission
torque, with the measurement events' noise, counts and delay); the result's metadata says
where it came from.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import ParameterError
from ..outputs.base import Output
from ..plant.base import FlexibleJointPlant
from .base import Controller, LoopDimensions, Measurement
from .compiled_law import TorqueFeedbackLaw
from .reference import (
    IK_DAMPING,
    IK_MAX_ITER,
    IK_TOLERANCE,
    JointReference,
    require_second_order,
)

__all__ = [
    "EQUILIBRIUM_ITERATIONS",
    "IMPEDANCE_CONDITION",
    "MOTOR_LOOP_MARGIN",
    "TorqueFeedbackImpedance",
    "TorqueFeedbackPBC",
    "static_link_angles",
    "storage_function",
]

#: Fixed-point iterations of q̄ = θ − K⁻¹g(q̄) (both engines; the error contracts by
#: ‖K⁻¹∂g/∂q‖ per iteration).
EQUILIBRIUM_ITERATIONS = 8

#: The design's bound on D_θ T / B_θ, the motor-side damping's step per control period
#: T: above the rotors decouple from the links and the zero-order-held damping becomes
#: unstable at 2; the design keeps half of that margin.
MOTOR_LOOP_MARGIN = 1.0

#: The largest condition of J (scaled per unit group) the impedance design inverts.
IMPEDANCE_CONDITION = 5.0


def static_link_angles(
    link: Any, stiffness: NDArray[np.float64], theta: NDArray[np.float64]
) -> NDArray[np.float64]:
    """q̄(θ): the link angles the springs hold at rest with the motors at θ, shape (n,).

    Parameters
    ----------
    link : LinkModel
        The (nominal) link model, its gravity on or off.
    stiffness : numpy.ndarray
        diag K, shape (n,), N·m/rad.
    theta : numpy.ndarray
        Motor angles, shape (n,), rad.
    """
    q = np.array(theta, dtype=float)
    for _ in range(EQUILIBRIUM_ITERATIONS):
        q = theta - link.gravity_torque(q) / stiffness
    return q


def storage_function(
    plant: FlexibleJointPlant,
    z: NDArray[np.float64],
    controller: TorqueFeedbackPBC,
    theta_d: NDArray[np.float64],
) -> float:
    """The regulator's storage function V (module docstring) at state z, J.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant (reduced model, linear springs; its link model gives M and V_g).
    z : numpy.ndarray
        State [q, q_m, q̇, q̇_m], shape (4n,).
    controller : TorqueFeedbackPBC
        The regulator (K_θ or K_x, B_θ, K).
    theta_d : numpy.ndarray
        The motor set point θ_d, shape (n,), rad; for a :class:`TorqueFeedbackImpedance`,
        the output's set point x_d, shape (m,).
    """
    n = plant.n
    q, th, dq, dth = z[:n], z[n : 2 * n], z[2 * n : 3 * n], z[3 * n : 4 * n]
    link, K = plant.link, controller.stiffness
    qb = static_link_angles(link, K, th)
    gb = link.gravity_torque(qb)
    rest = np.concatenate((qb, qb, np.zeros(2 * n)))  # q̄ with slack springs, at rest
    if isinstance(controller, TorqueFeedbackImpedance):  # theta_d: the output's set point
        e = controller.output.evaluate(link, qb, np.zeros(n)).x - theta_d
        potential = 0.5 * e @ (controller.stiffness_x @ e)
    else:
        e = th - theta_d
        potential = 0.5 * e @ (controller.kp * e)
    return float(
        link.kinetic_energy(q, dq) + 0.5 * dth @ (controller.motor_inertia * dth)
        + 0.5 * (th - q) @ (K * (th - q)) + potential
        + _gravity_energy(plant, z) - _gravity_energy(plant, rest) - 0.5 * gb @ (gb / K)
    )  # fmt: skip


def _gravity_energy(plant: FlexibleJointPlant, z: NDArray[np.float64]) -> float:
    n = plant.n
    return plant.potential_energy(z) - plant.spring_energy(z[n : 2 * n] - z[:n])


class TorqueFeedbackPBC(Controller):
    """Joint-torque feedback and passivity-based motor-side PD (module docstring).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The nominal plant: its link model gives g and the inverse kinematics, its springs
        K (the tangent stiffness at zero deflection), its rotors B = J_m.
    output : Output
        The output the reference is given in.
    kp, kd : array_like
        K_θ and D_θ per joint, shape (n,) or scalar, N·m/rad and N·m·s/rad.
    inertia_scale : array_like, optional
        β of B_θ = β B, shape (n,) or scalar, in (0, 1] (1: no inertia shaping).
    torque_damping : array_like, optional
        D_J per joint, shape (n,) or scalar, N·m·s/rad (0 by default).
    sample_time : float, optional
        Control period, s.
    """

    name = "torque_pbc"
    measures_joint_torque = True

    def __init__(
        self,
        plant: FlexibleJointPlant,
        output: Output,
        kp: ArrayLike,
        kd: ArrayLike,
        inertia_scale: ArrayLike = 0.5,
        torque_damping: ArrayLike = 0.0,
        sample_time: float | None = None,
    ) -> None:
        n = plant.n
        self.plant, self.output = plant, output
        self.kp, self.kd = as_vector("kp", kp, n), as_vector("kd", kd, n)
        beta = as_vector("inertia_scale", inertia_scale, n)
        if np.any(beta <= 0) or np.any(beta > 1):
            raise ParameterError("inertia_scale", beta.tolist(), "in (0, 1] (B_θ = β B)")
        self.inertia_scale = beta
        self.torque_damping = as_vector("torque_damping", torque_damping, n)
        if np.any(self.kp < 0) or np.any(self.kd < 0) or np.any(self.torque_damping < 0):
            raise ParameterError("kp, kd, torque_damping", None, "non-negative gains")
        self.sample_time = sample_time
        self.stiffness = np.asarray(plant.motor.stiffness.tangent_stiffness(np.zeros(n)), float)
        self.rotor_inertia = np.asarray(plant.motor.rotor_inertia, float)
        self.motor_inertia = beta * self.rotor_inertia
        self._ref = JointReference(plant, output)
        self._tau_prev: NDArray[np.float64] | None = None
        self._period = 0.0

    @classmethod
    def design(
        cls,
        plant: FlexibleJointPlant,
        output: Output,
        q: ArrayLike,
        omega_c: float,
        zeta_c: float = 1.0,
        inertia_scale: float = 0.5,
        sample_time: float | None = None,
        control_period: float = 1e-3,
    ) -> TorqueFeedbackPBC:
        """K_θ,i = H_ii ω_c², D_θ,i = 2ζ_c H_ii ω_c with H = M(q) + B_θ (any arm).

        B_θ = β B per joint, with β the given ``inertia_scale`` raised where the sampling
        needs it: β_i ≥ D_θ,i T / (B_i :data:`MOTOR_LOOP_MARGIN`), at most 1 (no inertia
        shaping on that joint; on an arm whose rotors are light against its links, such
        as the paper's, the sampled motor loop cannot make them lighter still).

        Parameters
        ----------
        plant : FlexibleJointPlant
            The nominal plant.
        output : Output
            The output.
        q : array_like
            The configuration M is evaluated at (e.g. the start), shape (n,), rad.
        omega_c : float
            Joint closed-loop bandwidth, rad/s (the ideal model's ω_n for a fair
            comparison).
        zeta_c : float, optional
            Closed-loop damping ratio.
        inertia_scale : float, optional
            The β of B_θ = β B asked for, in (0, 1].
        sample_time : float, optional
            Control period, s.
        control_period : float, optional
            The period T the design checks against when ``sample_time`` is not given
            (the loop's default dt), s.
        """
        qv = as_vector("q", q, plant.n)
        if not (0.0 < inertia_scale <= 1.0):
            raise ParameterError("inertia_scale", inertia_scale, "in (0, 1] (B_θ = β B)")
        B = np.asarray(plant.motor.rotor_inertia, float)
        M = np.diag(plant.link.mass_matrix(qv))
        T = float(sample_time or control_period)
        beta = np.full(plant.n, float(inertia_scale))
        for _ in range(3):  # D_θ grows with B_θ; three passes settle the bound
            D = 2.0 * zeta_c * (M + beta * B) * omega_c
            beta = np.clip(np.maximum(beta, D * T / (B * MOTOR_LOOP_MARGIN)), None, 1.0)
        H = M + beta * B
        return cls(plant, output, H * omega_c**2, 2.0 * zeta_c * H * omega_c, beta, 0.0,
                   sample_time)  # fmt: skip

    def reset(self, dims: LoopDimensions) -> None:
        """Forget the last torque reading and the inverse kinematics' warm start.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run (a second-order ideal model is required).
        """
        require_second_order(dims, self.name)
        self._ref.reset()
        self._tau_prev = None
        self._period = float(self.sample_time or dims.dt)

    def motor_set_point(self, q_d: NDArray[np.float64]) -> NDArray[np.float64]:
        """θ_d = q_d + K⁻¹g(q_d), shape (n,), rad.

        Parameters
        ----------
        q_d : numpy.ndarray
            Link set point, shape (n,), rad.
        """
        return q_d + self.plant.link.gravity_torque(q_d) / self.stiffness

    def outer(
        self,
        q_d: NDArray[np.float64],
        dq_d: NDArray[np.float64],
        theta: NDArray[np.float64],
        dtheta: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """The outer loop's u = K_θ(θ_d − θ) + D_θ(θ̇_d − θ̇) + g(q̄(θ)), shape (n,), N·m.

        Parameters
        ----------
        q_d, dq_d : numpy.ndarray
            Link reference and its rate, shape (n,).
        theta, dtheta : numpy.ndarray
            Motor angles and rates, shape (n,).
        """
        link = self.plant.link
        qb = static_link_angles(link, self.stiffness, theta)
        th_d = self.motor_set_point(q_d)
        return self.kp * (th_d - theta) + self.kd * (dq_d - dtheta) + link.gravity_torque(qb)

    def command(self, meas: Measurement) -> NDArray[np.float64]:
        """The outer loop's u at this sample (the joint PD on the reference's θ_d), shape (n,).

        Parameters
        ----------
        meas : Measurement
            The sample.
        """
        q_d, dq_d = self._ref(meas)
        return self.outer(q_d, dq_d, meas.qm, meas.dqm)

    def __call__(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """τ_m = B B_θ⁻¹ u + (I − B B_θ⁻¹)(τ_J + D_J K⁻¹ τ̇_J)."""
        if meas.tau_j is None:
            raise ParameterError("Measurement.tau_j", None, "a joint-torque reading "
                                 "(the loop gives one to measures_joint_torque laws)")  # fmt: skip
        tau_j = np.asarray(meas.tau_j, float)
        prev = tau_j if self._tau_prev is None else self._tau_prev
        rate = (tau_j - prev) / self._period
        self._tau_prev = tau_j.copy()
        u = self.command(meas)
        ratio = 1.0 / self.inertia_scale  # B B_θ⁻¹
        return ratio * u + (1.0 - ratio) * (tau_j + self.torque_damping * rate / self.stiffness)

    def compiled_law(self) -> TorqueFeedbackLaw:
        """The law's compiled spec (after :meth:`reset`)."""
        return TorqueFeedbackLaw(kv=np.zeros(self.plant.n), nominal=self.plant.link,
                                 kp=self.kp, kd=self.kd, stiffness=self.stiffness,
                                 inertia_scale=self.inertia_scale,
                                 torque_damping=self.torque_damping, period=self._period,
                                 iterations=EQUILIBRIUM_ITERATIONS,
                                 ik=(IK_TOLERANCE, IK_DAMPING, IK_MAX_ITER))  # fmt: skip

    def native_restore(self, calls: int, K_I_c: Any, er_prev: Any) -> None:
        """Keep the last torque reading and q_d the compiled run ended with.

        Parameters
        ----------
        calls : int
            Controller calls made (unused).
        K_I_c : tuple or None
            (last q_d, last τ_J reading), each shape (n,), or ``None`` before any call.
        er_prev : Any
            Unused.
        """
        if K_I_c is None:
            self._ref._q, self._tau_prev = None, None
        else:
            self._ref._q = np.array(K_I_c[0], float).ravel()
            self._tau_prev = np.array(K_I_c[1], float).ravel()

    def describe(self) -> dict[str, Any]:
        """The gains, the inertia shaping and where τ_J comes from."""
        return {**super().describe(), "kp": self.kp.tolist(), "kd": self.kd.tolist(),
                "inertia_scale": self.inertia_scale.tolist(),
                "torque_damping": self.torque_damping.tolist(),
                "joint_torque": "Measurement.tau_j: the transmission torque the loop's "
                "torque sensors read (with its measurement events)"}  # fmt: skip


class TorqueFeedbackImpedance(TorqueFeedbackPBC):
    """Joint-torque feedback and a Cartesian impedance on x(q̄(θ)) (module docstring).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The nominal plant.
    output : Output
        The output the impedance acts in (task space, or joint space), square.
    stiffness_x, damping_x : array_like
        K_x and D_x, shape (m, m) (symmetric, positive semi-definite) or (m,) (diagonal),
        in the output's units (N/m, N·m/rad and N·s/m, ...).
    inertia_scale : array_like, optional
        β of B_θ = β B, shape (n,) or scalar, in (0, 1].
    torque_damping : array_like, optional
        D_J per joint, shape (n,) or scalar, N·m·s/rad.
    sample_time : float, optional
        Control period, s.
    """

    name = "torque_impedance"

    def __init__(
        self,
        plant: FlexibleJointPlant,
        output: Output,
        stiffness_x: ArrayLike,
        damping_x: ArrayLike,
        inertia_scale: ArrayLike = 0.5,
        torque_damping: ArrayLike = 0.0,
        sample_time: float | None = None,
    ) -> None:
        super().__init__(plant, output, np.zeros(plant.n), np.zeros(plant.n), inertia_scale,
                         torque_damping, sample_time)  # fmt: skip
        m = output.dim
        self.stiffness_x = _spd("stiffness_x", stiffness_x, m)
        self.damping_x = _spd("damping_x", damping_x, m)

    @classmethod
    def design(
        cls,
        plant: FlexibleJointPlant,
        output: Output,
        q: ArrayLike,
        omega_c: float,
        zeta_c: float = 1.0,
        inertia_scale: float = 0.5,
        sample_time: float | None = None,
        control_period: float = 1e-3,
    ) -> TorqueFeedbackImpedance:
        """The joint design's K_θ, D_θ mapped to the output at q, K_x = J⁻ᵀK_θJ⁻¹ (any arm).

        Near a singular q, J⁻¹ would make K_x huge along the direction J barely moves,
        and the joint stiffness JᵀK_xJ it gives grow without bound as the arm leaves q;
        J's singular values are therefore floored at 1/:data:`IMPEDANCE_CONDITION` of the
        largest in the inverse (in the output's units, each component scaled by its unit
        group's largest column norm of J).

        Parameters are those of :meth:`TorqueFeedbackPBC.design`; J is the output's
        Jacobian at q.
        """
        joint = TorqueFeedbackPBC.design(plant, output, q, omega_c, zeta_c, inertia_scale,
                                         sample_time, control_period)  # fmt: skip
        qv = as_vector("q", q, plant.n)
        J = output.evaluate(plant.link, qv, np.zeros(plant.n)).jacobian
        units = [label.rpartition("(")[2] for label in output.labels]
        scale = np.ones(output.dim)
        for unit in dict.fromkeys(units):
            rows = [i for i, u in enumerate(units) if u == unit]
            scale[rows] = max(np.abs(J[rows]).max(), 1e-12)
        U, S, Vt = np.linalg.svd(J / scale[:, None])
        S = np.maximum(S, S.max() / IMPEDANCE_CONDITION)
        Ji = (Vt.T / S) @ U.T / scale[None, :]  # the floored inverse of J
        K_x, D_x = Ji.T @ np.diag(joint.kp) @ Ji, Ji.T @ np.diag(joint.kd) @ Ji
        return cls(plant, output, 0.5 * (K_x + K_x.T), 0.5 * (D_x + D_x.T),
                   joint.inertia_scale, 0.0, sample_time)  # fmt: skip

    def reset(self, dims: LoopDimensions) -> None:
        """Forget the last torque reading; check the output's size.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run (a second-order ideal model is required).
        """
        super().reset(dims)
        if self.stiffness_x.shape != (dims.m, dims.m):
            raise ParameterError("stiffness_x", self.stiffness_x.shape, f"({dims.m}, {dims.m})")

    def impedance(
        self,
        x_d: NDArray[np.float64],
        v_d: NDArray[np.float64],
        theta: NDArray[np.float64],
        dtheta: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """The outer loop's u = J̄ᵀ[K_x(x_d − x(q̄)) + D_x(ẋ_d − J̄θ̇)] + g(q̄), shape (n,).

        Parameters
        ----------
        x_d, v_d : numpy.ndarray
            The output's reference and its rate, shape (m,).
        theta, dtheta : numpy.ndarray
            Motor angles and rates, shape (n,).
        """
        link, K, n = self.plant.link, self.stiffness, self.plant.n
        qb = static_link_angles(link, K, theta)
        s = self.output.evaluate(link, qb, np.zeros(n))
        dq_dth = np.linalg.inv(np.eye(n) + link.gravity_torque_derivative(qb) / K[:, None])
        Jb = s.jacobian @ dq_dth
        f = self.stiffness_x @ (x_d - s.x) + self.damping_x @ (v_d - Jb @ dtheta)
        return Jb.T @ f + link.gravity_torque(qb)

    def command(self, meas: Measurement) -> NDArray[np.float64]:
        """The impedance's u at this sample, on the ideal model's [x_rm; ẋ_rm], shape (n,).

        Parameters
        ----------
        meas : Measurement
            The sample.
        """
        m = self.output.dim
        return self.impedance(meas.x_m[:m], meas.x_m[m : 2 * m], meas.qm, meas.dqm)

    def compiled_law(self) -> TorqueFeedbackLaw:
        """The law's compiled spec (after :meth:`reset`): the joint law's, with K_x, D_x."""
        return dataclasses.replace(super().compiled_law(), stiffness_x=self.stiffness_x,
                                   damping_x=self.damping_x)  # fmt: skip

    def describe(self) -> dict[str, Any]:
        """The impedance, the inertia shaping and where τ_J comes from."""
        out = super().describe()
        del out["kp"], out["kd"]
        return {**out, "stiffness_x": self.stiffness_x.tolist(),
                "damping_x": self.damping_x.tolist()}  # fmt: skip


def _spd(name: str, value: ArrayLike, m: int) -> NDArray[np.float64]:
    """A symmetric positive semi-definite (m, m) matrix from a matrix or a diagonal."""
    a = np.asarray(value, dtype=float)
    A = np.diag(np.broadcast_to(a, (m,))) if a.ndim <= 1 else a
    if A.shape != (m, m) or not np.all(np.isfinite(A)) or not np.allclose(A, A.T):
        raise ParameterError(name, a.tolist(), f"a symmetric ({m}, {m}) matrix or {m} values")
    if np.linalg.eigvalsh(A).min() < -1e-12 * max(1.0, np.abs(A).max()):
        raise ParameterError(name, a.tolist(), "positive semi-definite")
    return A
