"""Exact feedback linearisation of the reduced flexible-joint model (Spong 1987), any arm.

The reduced model of eqs. (1)–(2) with a linear spring K and no friction,

    M(q) q̈ + n(q, q̇) = K(q_m − q),        J_m q̈_m + K(q_m − q) = τ,

has the link angles q as a linearising output of relative degree four (M. W. Spong,
"Modeling and control of elastic joint robots", ASME J. Dyn. Sys. Meas. Control 109(4),
1987; A. De Luca and W. Book, "Robots with flexible elements", Springer Handbook of
Robotics, 2016, Sec. 11.1.4). Write f(q, q̇, q̈) = M(q)q̈ + n(q, q̇) for the inverse
dynamics (RNEA). Along the motion, f = K(q_m − q), so

* q̈ = M⁻¹(K(q_m − q) − n)                                   (forward dynamics),
* q⃛ = M⁻¹(K(q̇_m − q̇) − h₁),  h₁ = ∂f/∂q q̇ + ∂f/∂q̇ q̈           (the RNEA derivatives),
* K(q̈_m − q̈) = M q⁽⁴⁾ + h₂,   h₂ = d²f/dt² at q⁽⁴⁾ = 0,

and the law

    τ = J_m [q̈ + K⁻¹(M v + h₂)] + K(q_m − q),
    v = q_d⁽⁴⁾ + k₃(q⃛_d − q⃛) + k₂(q̈_d − q̈) + k₁(q̇_d − q̇) + k₀(q_d − q)

makes every joint's error e = q_d − q obey e⁽⁴⁾ + k₃e⃛ + k₂ë + k₁ė + k₀e = 0, placed by pole
assignment (four poles at −ω_c by default: k₀ = ω_c⁴, k₁ = 4ω_c³, k₂ = 6ω_c², k₃ = 4ω_c).
The law needs the full state (link and motor angles and rates); the jerk-level signals
q̈, q⃛ and h₂ it computes from the nominal model, as the literature does. h₂ is the second
derivative of f along the cubic path q(s) = q ⊕ (q̇s + q̈s²/2 + q⃛s³/6) and its derivatives,
by the five-point central difference with step :data:`JERK_STEP` (truncation O(s⁴),
rounding about 10⁻¹¹ of |f|; both engines use the same formula).

In task space (any square output x = h(q): a frame's position, its SO(3) logarithm, any
subset) the output is linearised instead, x⁽⁴⁾ = J_y q⁽⁴⁾ + d with d = x⁽⁴⁾ at q⁽⁴⁾ = 0: ẋ =
J_y q̇ exactly, and ẍ, x⃛ and d are the first to third derivatives of the exact rate
ẋ(s) = J_y(q(s)) q̇(s) along the same cubic path, by five-point differences (on the nominal
kinematics, both engines).
The law takes the joint snap q⁽⁴⁾ = J_y⁻¹(v − d), v the error law above written on x, so
that every component's error e = x_d − x obeys the same fourth-order dynamics while J_y
stays regular (a singularity is the law's, as for every task-space law).

The law is exact for the reduced model only. A nominal plant whose rotors couple inertially
to the links (the Appendix's S, coupling ``"constant"``, or the rotor bodies of
``"rotor_bodies"``) adds S(q)q̈_m to the link equation, and with it the input at the link's
acceleration level: static state feedback no longer linearises the arm (De Luca and Book,
Sec. 11.1.4). Dynamic feedback does (A. De Luca and P. Lucibello, "A general algorithm for
dynamic feedback linearization of robots with elastic joints", ICRA 1998), at the price of
the linearising output's relative degree 2d + 4 and of the link dynamics' time derivatives
up to order 2d + 2, d the longest chain of links j → k → … each coupled to a later rotor
(S_jk ≠ 0) (the reduced model: d = 0, relative degree 4 and h₂; the UR5 of the bundled
battery: d = 3, relative degree 10): :mod:`~fjmanip.controllers.dynamic_feedback`.
Designed on such a plant, this law inverts the plant's reduced model (S left out) and warns
(:class:`~fjmanip.errors.ModelCouplingWarning`); its description records the coupling
left out.

The reference is the ideal model's state (eq. (7)): x_d = x_rm, ẋ_d = ẋ_rm, and its
higher derivatives from the ideal model itself, ẋ_m = A x_m + B u_m, ẍ_m = A ẋ_m + B u̇_m,
x⃛_m = A ẍ_m + B ü_m, with the command's rates u̇_m = [ẋ_rd; ẍ_rd] and ü_m = [ẍ_rd; 0],
where ẍ_rd is the difference of the two last commanded rates over the control period
(exact on a piecewise-linear command such as the paper's square, whose corners it sees
as one sample's velocity step; O(dt) on a curved one; zero at the first call) and the
command's jerk x⃛_rd is neglected.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import ModelCouplingWarning, ParameterError
from ..outputs.base import Output
from ..outputs.joint_space import JointSpaceOutput
from ..plant.base import FlexibleJointPlant
from .base import Controller, LoopDimensions, Measurement
from .compiled_law import FeedbackLinearizationLaw
from .differences import CommandRate, central_difference, reference_derivatives
from .reference import require_square_loop

__all__ = [
    "JERK_STEP",
    "FeedbackLinearization",
    "bandwidth_gains",
    "chain_gains",
    "coupling_depth",
    "jerk_level_terms",
    "output_jet",
    "pole_gains",
]

#: The time step s of the five-point difference for h₂ = d²f/ds² (both engines), s.
JERK_STEP = 2e-3


def coupling_depth(plant: FlexibleJointPlant) -> int:
    """d, the longest chain of links j → k → … each coupled to a later rotor (S_jk ≠ 0).

    The inertial coupling S(q) (the off-diagonal block of the plant's inertia matrix in
    (q̇, q̇_m)) is read at the neutral configuration and at a fixed generic one (an entry
    a_j · a_k can vanish at one configuration only). Linearising the link angles by
    dynamic feedback needs relative degree 2d + 4 (module docstring); d = 0 is the
    reduced model.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant.

    Returns
    -------
    int
        d, between 0 and n − 1.
    """
    n = plant.n
    if plant.motor.coupling == "none":
        return 0
    generic = np.sin(1.0 + 0.7 * np.arange(n))  # no special angle, the same every call
    coupled = np.zeros((n, n), dtype=bool)
    for q in (np.zeros(n), generic):
        coupled |= np.abs(plant.inertia_matrix(q)[:n, n:]) > 1e-12
    depth = [0] * n
    for j in reversed(range(n)):  # S is strictly upper triangular on a serial arm
        depth[j] = max((1 + depth[k] for k in range(j + 1, n) if coupled[j, k]), default=0)
    return max(depth, default=0)


def chain_gains(poles: ArrayLike) -> NDArray[np.float64]:
    """k₀ … k_{N−1} of e⁽ᴺ⁾ + k_{N−1}e⁽ᴺ⁻¹⁾ + … + k₀e = 0 with the given N poles.

    Parameters
    ----------
    poles : array_like
        N ≥ 1 poles, 1/s, real and negative or in conjugate pairs with negative real parts.

    Returns
    -------
    numpy.ndarray
        [k₀, …, k_{N−1}], shape (N,).
    """
    p = np.asarray(poles, dtype=complex).ravel()
    if p.size < 1 or not np.all(np.isfinite(p)) or np.any(p.real >= 0):
        raise ParameterError("poles", np.asarray(poles).tolist(), "poles with negative real "
                             "parts (conjugate pairs for complex ones)")  # fmt: skip
    c = np.poly(p)
    if np.abs(c.imag).max() > 1e-9 * np.abs(c).max():
        raise ParameterError("poles", p.tolist(), "conjugate pairs for complex poles")
    return np.asarray(c.real[:0:-1], dtype=float)


def pole_gains(poles: ArrayLike) -> NDArray[np.float64]:
    """k₀, k₁, k₂, k₃ of e⁽⁴⁾ + k₃e⃛ + k₂ë + k₁ė + k₀e = 0 with the given four poles.

    :func:`chain_gains` for exactly four poles.

    Parameters
    ----------
    poles : array_like
        Four poles, 1/s, each real and negative or in conjugate pairs with negative
        real parts.

    Returns
    -------
    numpy.ndarray
        [k₀, k₁, k₂, k₃], shape (4,).
    """
    if np.asarray(poles).size != 4:
        raise ParameterError("poles", np.asarray(poles).tolist(), "four poles with negative "
                             "real parts (conjugate pairs for complex ones)")  # fmt: skip
    return chain_gains(poles)


def bandwidth_gains(ideal_model: Any, omega_c: float | None, count: int) -> NDArray[np.float64]:
    """:func:`chain_gains` of ``count`` poles at −ω_c, ω_c the ideal model's bandwidth by default.

    Parameters
    ----------
    ideal_model : IdealModel
        Eq. (7); its ``bandwidth`` (rad/s) is the default ω_c.
    omega_c : float or None
        The error dynamics' bandwidth, rad/s.
    count : int
        The error dynamics' order.
    """
    w = ideal_model.bandwidth if omega_c is None else float(omega_c)
    if not w > 0:
        raise ParameterError("omega_c", w, "a positive bandwidth, rad/s")
    return chain_gains([-w] * count)


def jerk_level_terms(
    link: Any,
    stiffness: NDArray[np.float64],
    q: NDArray[np.float64],
    dq: NDArray[np.float64],
    qm: NDArray[np.float64],
    dqm: NDArray[np.float64],
    step: float = JERK_STEP,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """q̈, q⃛, M(q) and h₂ of the reduced model with a linear spring (module docstring).

    Parameters
    ----------
    link : LinkModel
        The (nominal) link model.
    stiffness : numpy.ndarray
        diag K, shape (n,), N·m/rad.
    q, dq, qm, dqm : numpy.ndarray
        Link and motor angles and rates, shape (n,).
    step : float, optional
        The difference step of h₂, s.

    Returns
    -------
    tuple of numpy.ndarray
        q̈ (n,) rad/s², q⃛ (n,) rad/s³, M (n, n) kg·m², h₂ (n,) N·m/s².
    """
    ddq = link.forward_dynamics(q, dq, stiffness * (qm - q))
    d_q, d_v, M = link.inverse_dynamics_derivatives(q, dq, ddq)
    h1 = d_q @ dq + d_v @ ddq
    dddq = np.linalg.solve(M, stiffness * (dqm - dq) - h1)
    f = []
    for j in range(-2, 3):
        s = j * step
        path = link.integrate(q, s * (dq + s * (ddq / 2.0 + s * dddq / 6.0)))
        f.append(link.inverse_dynamics(path, dq + s * (ddq + s * dddq / 2.0), ddq + s * dddq))
    h2 = central_difference(f, step, 2)
    return ddq, dddq, M, h2


def output_jet(
    link: Any,
    output: Output,
    q: NDArray[np.float64],
    dq: NDArray[np.float64],
    ddq: NDArray[np.float64],
    dddq: NDArray[np.float64],
    step: float = JERK_STEP,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """x, ẋ, ẍ, x⃛ and the drift d = x⁽⁴⁾ at q⁽⁴⁾ = 0 of an output, and its J_y.

    Along the cubic path q(s) = q ⊕ (q̇s + q̈s²/2 + q⃛s³/6) (module docstring): ẋ = J_y q̇,
    the rest by the five-point differences of the exact rate ẋ(s) = J_y(q(s)) q̇(s) with
    step ``step`` (a difference of the rate, not of x: one order less to lose digits to).

    Parameters
    ----------
    link : LinkModel
        The (nominal) link model.
    output : Output
        A square output.
    q, dq, ddq, dddq : numpy.ndarray
        Link angles and their first three derivatives, shape (n,).
    step : float, optional
        The difference step, s.

    Returns
    -------
    tuple of numpy.ndarray
        [x, ẋ, ẍ, x⃛, d], shape (5, m), in the output's units per sᵏ; J_y, shape (m, n).
    """
    sample = output.evaluate(link, q, dq)
    rates = []
    for j in range(-2, 3):
        s = j * step
        path = link.integrate(q, s * (dq + s * (ddq / 2.0 + s * dddq / 6.0)))
        rates.append(output.evaluate(link, path, dq + s * (ddq + s * dddq / 2.0)).xdot)
    derivatives = [central_difference(rates, step, k) for k in (1, 2, 3)]
    return np.array([sample.x, sample.xdot, *derivatives]), sample.jacobian


class FeedbackLinearization(Controller):
    """Exact feedback linearisation of the reduced model, joint or task space (module docstring).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The nominal plant: its link model (M, n, with its gravity), its springs' tangent
        stiffness at zero deflection K and its rotor inertias J_m (right or wrong).
    output : Output
        A square output: joint space (the linearising output is q) or task space (x(q),
        through J_y⁻¹).
    ideal_model : IdealModel
        Eq. (7), second order: the reference and its derivatives.
    gains : array_like
        [k₀, k₁, k₂, k₃] of the error dynamics (:func:`pole_gains`), shape (4,).
    sample_time : float, optional
        Control period, s.
    """

    name = "feedback_linearization"

    def __init__(
        self,
        plant: FlexibleJointPlant,
        output: Output,
        ideal_model: Any,
        gains: ArrayLike,
        sample_time: float | None = None,
    ) -> None:
        output.check_square(plant.link)
        self.plant, self.output, self.ideal_model = plant, output, ideal_model
        self.gains = as_vector("gains", gains, 4)
        k0, k1, k2, k3 = self.gains  # Routh-Hurwitz for s⁴ + k3 s³ + k2 s² + k1 s + k0
        if np.any(self.gains <= 0) or k3 * k2 <= k1 or k3 * k2 * k1 <= k1 * k1 + k3 * k3 * k0:
            raise ParameterError(
                "gains", self.gains.tolist(),
                "k0..k3 of a Hurwitz polynomial s⁴ + k3 s³ + k2 s² + k1 s + k0 (pole_gains)",
            )  # fmt: skip
        self.sample_time = sample_time
        #: The nominal plant's rotor–link coupling the law leaves out (``None``: none).
        self.coupling_ignored: str | None = None
        d = coupling_depth(plant)
        if d > 0:
            self.coupling_ignored = str(plant.motor.coupling)
            warnings.warn(
                ModelCouplingWarning(
                    f"feedback linearisation inverts the reduced model (S = 0), but the "
                    f"nominal plant's rotors couple to its links (coupling="
                    f"{plant.motor.coupling!r}, chains of coupled links d = {d}); static "
                    "feedback does not linearise that model (De Luca's dynamic feedback "
                    f"does, with relative degree 2d + 4 = {2 * d + 4}: "
                    "DynamicFeedbackLinearization, law 'dynamic_feedback_linearization'), "
                    "so the law leaves the coupling out and may diverge where it is large. "
                    "Design it on the reduced model (coupling='none') to make that choice "
                    "explicit",
                    str(plant.motor.coupling),
                ),
                stacklevel=2,
            )
        n = plant.n
        self._k = np.asarray(plant.motor.stiffness.tangent_stiffness(np.zeros(n)), float)
        self._jm = np.asarray(plant.motor.rotor_inertia, float)
        self._command = CommandRate()

    @classmethod
    def design(
        cls,
        plant: FlexibleJointPlant,
        output: Output,
        ideal_model: Any,
        omega_c: float | None = None,
        sample_time: float | None = None,
    ) -> FeedbackLinearization:
        """Four error poles at −ω_c, ω_c the ideal model's bandwidth by default (any arm).

        Parameters
        ----------
        plant : FlexibleJointPlant
            The nominal plant.
        output : Output
            A square output (joint or task space).
        ideal_model : IdealModel
            Eq. (7), second order.
        omega_c : float, optional
            The error dynamics' bandwidth, rad/s.
        sample_time : float, optional
            Control period, s.
        """
        return cls(plant, output, ideal_model, bandwidth_gains(ideal_model, omega_c, 4),
                   sample_time)  # fmt: skip

    def reset(self, dims: LoopDimensions) -> None:
        """Check the loop's sizes (a square output, second-order ideal model); forget ẋ_rd.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run.
        """
        require_square_loop(dims, self.name)
        self._command.reset(self.sample_time or dims.dt)

    def reference(
        self,
        x_m: NDArray[np.float64],
        u_m: NDArray[np.float64],
        command_acceleration: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """q_d, q̇_d, q̈_d, q⃛_d and q_d⁽⁴⁾ from the ideal model, shape (5, n).

        Parameters
        ----------
        x_m, u_m : numpy.ndarray
            The ideal model's state [x_rm; ẋ_rm] and input [x_rd; ẋ_rd], shape (2n,).
        command_acceleration : numpy.ndarray, optional
            ẍ_rd, shape (n,), rad/s²; zero by default.
        """
        im = self.ideal_model
        return reference_derivatives(im.A, im.B, x_m, u_m, 4, command_acceleration)

    def __call__(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """τ = J_m[q̈ + K⁻¹(M v + h₂)] + K(q_m − q)."""
        ref = self.reference(meas.x_m, meas.u_m, self._command.acceleration(meas.u_m))
        K = self._k
        ddq, dddq, M, h2 = jerk_level_terms(self.plant.link, K, meas.q, meas.dq, meas.qm,
                                            meas.dqm)  # fmt: skip
        k0, k1, k2, k3 = self.gains
        joint = isinstance(self.output, JointSpaceOutput)
        if joint:
            x = np.array([meas.q, meas.dq, ddq, dddq])
        else:
            x, J = output_jet(self.plant.link, self.output, meas.q, meas.dq, ddq, dddq)
        v = ref[4] + k3 * (ref[3] - x[3]) + k2 * (ref[2] - x[2]) + k1 * (ref[1] - x[1])
        v = v + k0 * (ref[0] - x[0])
        if not joint:
            v = np.linalg.solve(J, v - x[4])  # the joint snap q⁽⁴⁾ that gives x⁽⁴⁾ = v
        return self._jm * (ddq + (M @ v + h2) / K) + K * (meas.qm - meas.q)

    def compiled_law(self) -> FeedbackLinearizationLaw:
        """The law's compiled spec."""
        im = self.ideal_model
        return FeedbackLinearizationLaw(kv=np.zeros(self.plant.n), nominal=self.plant.link,
                                        gains=self.gains, stiffness=self._k,
                                        rotor_inertia=self._jm, A=np.asarray(im.A, float),
                                        B=np.asarray(im.B, float), step=JERK_STEP,
                                        period=self._command.period)  # fmt: skip

    def native_restore(self, calls: int, K_I_c: Any, er_prev: Any) -> None:
        """Keep the last commanded rate ẋ_rd the compiled run ended with.

        Parameters
        ----------
        calls : int
            Controller calls made (unused).
        K_I_c : numpy.ndarray or None
            The last ẋ_rd, shape (n,), or ``None`` before any call.
        er_prev : Any
            Unused.
        """
        self._command.restore(K_I_c)

    def describe(self) -> dict[str, Any]:
        """The error-dynamics gains and the model's origin."""
        poles = np.roots([1.0, *self.gains[::-1]])
        return {**super().describe(), "gains": self.gains.tolist(),
                "poles": [[float(p.real), float(p.imag)] for p in poles],
                "coupling_ignored": self.coupling_ignored,
                "model": self.plant.describe()}  # fmt: skip
