"""De Luca's dynamic feedback linearisation of a flexible-joint arm with rotor–link coupling.

The complete model of an arm whose rotor j rides on link j − 1 (the Appendix's (A1)–(A2),
coupling ``"constant"``; any serial arm of revolute joints, coupling ``"rotor_bodies"``)
has the rotors' accelerations in the link equation,

    ℓ(q, q_m) ≡ M(q)q̈ + S(q)q̈_m + n(q, q̇, q̇_m) = K(q_m − q),
    μ(q, q_m) ≡ S(q)ᵀq̈ + J_m q̈_m + n_m(q, q̇) = τ − K(q_m − q),

ℓ and μ the link and rotor rows of the plant's inverse dynamics (RNEA on the 2n-body tree
for ``"rotor_bodies"``, RNEA plus S q̈_m and Sᵀq̈ for ``"constant"``). S is strictly upper
triangular: link j feels only the rotors it carries further out. Static feedback then
no longer linearises the arm (Spong's law, :mod:`~fjmanip.controllers.
feedback_linearization`, needs S = 0), but dynamic feedback does, with the link angles q
as the linearising output (A. De Luca and P. Lucibello, "A general algorithm for dynamic
feedback linearization of robots with elastic joints", ICRA 1998; A. De Luca and W. Book,
"Robots with flexible elements", Springer Handbook of Robotics, 2016, Sec. 11.1.4).

Here it is built from the flat parametrisation. Row j of the link equation gives

    q_m,j = q_j + K_j⁻¹ ℓ_j(q, q_m,{k > j}),

which needs the rotors further out only (S strictly upper triangular): back-substituted from
the last joint to the first, it writes q_m and then τ = μ + K(q_m − q) as functions of q and
its time derivatives up to order N = 2d + 4, d the longest chain of links j → k → … each
coupled to a later rotor (:func:`~fjmanip.controllers.feedback_linearization.
coupling_depth`). Every derivative is exact: ℓ and μ are evaluated on Taylor series along
q's jet (:class:`~fjmanip.robot.taylor.TaylorModel`), not differenced. The law

* keeps q's derivatives of order 4 … N − 1 as its compensator's state ξ (2dn numbers; none
  for the reduced model, where the law is Spong's static one);
* finds q̈ and q⃛ from the measured (q, q_m, q̇, q̇_m) and ξ by Newton's method on the
  flat map's first two coefficients, q_m(q, …) = q_m and q̇_m(q, …) = q̇_m (to
  :data:`NEWTON_TOLERANCE`, warm-started from the last sample; the chord method: the
  Jacobian, by central differences, is kept across samples for up to
  :data:`CHORD_ITERATIONS` iterations, a :class:`~fjmanip.errors.ControllerError` if it
  does not converge in twelve);
* sets q⁽ᴺ⁾ = v = q_d⁽ᴺ⁾ + Σ_{i<N} k_i (q_d⁽ⁱ⁾ − q⁽ⁱ⁾), the error dynamics
  e⁽ᴺ⁾ + k_{N−1}e⁽ᴺ⁻¹⁾ + … + k₀e = 0 placed by pole assignment (N poles at −ω_c by
  default), and applies the τ of the flat map;
* integrates ξ over the control period as the chain of integrators it is, v held.

The torque is held over the control period T (zero-order hold), which lags the law by T/2
on average: the τ applied is the flat map's at the jet shifted half a period ahead
(``predict_hold``, exact for the polynomial motion the compensator integrates), which
makes the hold's mean the law's and the tracking error's deviation from the design
second order in T (first order without it).

In closed loop with the exact model and a continuous-time law, every joint's error obeys the
designed N-th order dynamics; sampled with a zero-order hold it does so to O(T). The
reference is the ideal model's (eq. (7)) state and its derivatives up to order N from the
ideal model itself, as for Spong's law (the command's rates beyond ẍ_rd neglected).

In task space (any square output x = h(q): a frame's position, its SO(3) logarithm, any
subset) the output is linearised instead: x's series along q's jet
(:class:`~fjmanip.outputs.series.OutputSeries`, exact) gives x … x⁽ᴺ⁻¹⁾ and the drift
d = x⁽ᴺ⁾ at q⁽ᴺ⁾ = 0 of x⁽ᴺ⁾ = J_y q⁽ᴺ⁾ + d, and the law takes q⁽ᴺ⁾ = J_y⁻¹(v − d), v the
error law written on x, while J_y stays regular.

The law needs the full state (link and motor angles and rates) and a nominal plant with
linear springs (their tangent stiffness at zero deflection) and no friction or transmission
damping (both left out of the inverse, as for Spong's law).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import ControllerError, ParameterError
from ..motor.coupling import rotor_body_model
from ..outputs.base import Output
from ..outputs.joint_space import JointSpaceOutput
from ..outputs.series import OutputSeries, log_rate_coefficients
from ..plant.base import FlexibleJointPlant
from ..robot.taylor import TaylorModel, derivative
from .base import Controller, LoopDimensions, Measurement
from .compiled_law import DynamicFeedbackLaw
from .differences import CommandRate, reference_derivatives
from .feedback_linearization import bandwidth_gains, coupling_depth
from .reference import require_square_loop

__all__ = [
    "CHORD_ITERATIONS",
    "NEWTON_TOLERANCE",
    "CoupledInverseDynamics",
    "DynamicFeedbackLinearization",
    "shifted_jet",
]

#: Newton's method stops when the step in (q̈, q⃛) is below this fraction of their size.
NEWTON_TOLERANCE = 1e-12
#: Iterations with a kept Jacobian (the chord method, across samples too) before it is
#: evaluated afresh; the first call evaluates one.
CHORD_ITERATIONS = 3
_MAX_NEWTON = 12


def shifted_jet(jet: NDArray[np.float64], s: float) -> NDArray[np.float64]:
    """The jet of the same polynomial motion about t + s: c'_k = Σ_{j≥k} C(j, k) sʲ⁻ᵏ c_j.

    Parameters
    ----------
    jet : numpy.ndarray
        Taylor coefficients, shape (L, …).
    s : float
        The shift, s.
    """
    L = jet.shape[0]
    out = np.zeros_like(jet)
    for k in range(L):
        for j in range(k, L):
            out[k] += jet[j] * (math.comb(j, k) * s ** (j - k))
    return out


class CoupledInverseDynamics:
    """The rows ℓ and μ of a plant's inverse dynamics, on jets of q and q_m (module docstring).

    Parameters
    ----------
    plant : FlexibleJointPlant
        A fixed-base plant of coupling ``"none"``, ``"constant"`` or ``"rotor_bodies"``.
    """

    def __init__(self, plant: FlexibleJointPlant) -> None:
        from ..plant.floating import FreeFloatingPlant

        if isinstance(plant, FreeFloatingPlant):
            raise ParameterError("plant", plant.name or type(plant).__name__, "a fixed-base "
                                 "plant (the law inverts a serial arm's model)")  # fmt: skip
        self.n = n = plant.n
        self.coupling = str(plant.motor.coupling)
        self._jm = np.asarray(plant.motor.rotor_inertia, float)
        self._S = np.zeros((n, n))
        self._Mr = np.zeros((n, n))
        #: The 2n-body tree of a rotor-body plant (``None`` for the other couplings).
        self.coupled_tree: Any = None
        self._li = self._ri = np.zeros(n, dtype=np.int32)
        if self.coupling == "rotor_bodies":
            aug, li, ri = rotor_body_model(plant.link, self._jm)
            self.coupled_tree = aug
            self._rnea = TaylorModel(aug).rnea
            self._li, self._ri = np.asarray(li, dtype=np.int32), np.asarray(ri, dtype=np.int32)
        else:
            self._rnea = TaylorModel(plant.link.model).rnea
            if self.coupling == "constant":
                self._S = np.asarray(plant.coupling_matrix, float)
                if plant.motor.rotor_on_link_inertia:
                    self._Mr = (self._S / self._jm) @ self._S.T

    @property
    def links(self) -> NDArray[np.int32]:
        """The links' coordinates in :attr:`coupled_tree`, shape (n,) (zeros without it)."""
        return self._li.copy()

    @property
    def rotors(self) -> NDArray[np.int32]:
        """The rotors' coordinates in :attr:`coupled_tree`, shape (n,) (zeros without it)."""
        return self._ri.copy()

    @property
    def coupling_matrix(self) -> NDArray[np.float64]:
        """S of coupling ``"constant"`` (zero otherwise), shape (n, n), kg·m²."""
        return self._S.copy()

    @property
    def rotor_link_inertia(self) -> NDArray[np.float64]:
        """S J_m⁻¹ Sᵀ added to M with ``rotor_on_link_inertia`` (else zero), shape (n, n)."""
        return self._Mr.copy()

    def __call__(
        self, q: NDArray[np.float64], qm: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """ℓ and μ along the jets of q and q_m.

        Parameters
        ----------
        q, qm : numpy.ndarray
            Jets of the link and motor angles, shape (L + 2, …, n), rad per sᵏ.

        Returns
        -------
        tuple of numpy.ndarray
            The jets of ℓ and μ, each shape (L, …, n), N·m per sᵏ.
        """
        dq, dqm = derivative(q), derivative(qm)
        ddq, ddqm = derivative(dq), derivative(dqm)
        L = ddq.shape[0]
        if self.coupling == "rotor_bodies":
            shape = (*q.shape[:-1], 2 * self.n)
            jets = []
            for a, b in ((q, qm), (dq, dqm), (ddq, ddqm)):
                x = np.empty(shape)[:L]
                x[..., self._li], x[..., self._ri] = a[:L], b[:L]
                jets.append(x)
            tau = self._rnea(*jets)
            return tau[..., self._li], tau[..., self._ri]
        link = self._rnea(q[:L], dq[:L], ddq)
        if self.coupling == "constant":
            link = link + ddqm @ self._S.T + ddq @ self._Mr.T
        return link, self._jm * ddqm + ddq @ self._S


class DynamicFeedbackLinearization(Controller):
    """Exact linearisation of the coupled model by dynamic feedback (module docstring).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The nominal plant: its link model, its coupling (S, or the rotor bodies), its
        springs' tangent stiffness at zero deflection K and its rotor inertias J_m.
    output : Output
        A square output: joint space (the linearising output is q) or task space (x(q),
        through J_y⁻¹).
    ideal_model : IdealModel
        Eq. (7), second order: the reference and its derivatives.
    gains : array_like
        [k₀, …, k_{N−1}] of the error dynamics (:func:`chain_gains`), shape (N,),
        N = 2d + 4 the output's relative degree (:attr:`order`).
    sample_time : float, optional
        Control period, s.
    initial : array_like, optional
        The compensator's start ξ(0) = [q⁽⁴⁾; …; q⁽ᴺ⁻¹⁾](0), shape (N − 4, n), rad/sᵏ;
        zero (at rest) by default.
    predict_hold : bool, optional
        Apply the flat map's τ half a control period ahead along the jet (the mean over
        the zero-order hold, module docstring); ``False``: the τ of the sample itself.
    """

    name = "dynamic_feedback_linearization"

    def __init__(
        self,
        plant: FlexibleJointPlant,
        output: Output,
        ideal_model: Any,
        gains: ArrayLike,
        sample_time: float | None = None,
        initial: ArrayLike | None = None,
        predict_hold: bool = True,
    ) -> None:
        output.check_square(plant.link)
        self.plant, self.output, self.ideal_model = plant, output, ideal_model
        self._series = OutputSeries(output, plant.link)
        self._joint = isinstance(output, JointSpaceOutput)
        self.model = CoupledInverseDynamics(plant)
        self.depth = coupling_depth(plant)
        #: The linearising output's relative degree N = 2d + 4.
        self.order = N = 2 * self.depth + 4
        self.gains = as_vector("gains", gains, N)
        roots = np.roots([1.0, *self.gains[::-1]])
        if not np.all(roots.real < 0):
            raise ParameterError("gains", self.gains.tolist(), f"k0..k{N - 1} of a Hurwitz "
                                 f"polynomial of degree {N} (chain_gains)")  # fmt: skip
        n = plant.n
        self.initial = np.zeros((N - 4, n))
        if initial is not None:
            start = np.asarray(initial, dtype=float)
            if start.size != (N - 4) * n or not np.all(np.isfinite(start)):
                raise ParameterError("initial", start.tolist(), f"finite q⁽⁴⁾ … q⁽{N - 1}⁾, "
                                     f"shape ({N - 4}, {n})")  # fmt: skip
            self.initial = start.reshape(N - 4, n)
        self.sample_time = sample_time
        self.predict_hold = bool(predict_hold)
        self._k = np.asarray(plant.motor.stiffness.tangent_stiffness(np.zeros(n)), float)
        self._command = CommandRate()
        self._fact = np.array([math.factorial(k) for k in range(N + 1)], dtype=float)
        self._xi = self.initial.copy()
        self._u: NDArray[np.float64] | None = None
        self._jacobian: NDArray[np.float64] | None = None
        self._period = 0.0
        #: Newton iterations made since :meth:`reset` (each one residual, or a Jacobian).
        self.newton_iterations = 0

    @classmethod
    def design(
        cls,
        plant: FlexibleJointPlant,
        output: Output,
        ideal_model: Any,
        omega_c: float | None = None,
        sample_time: float | None = None,
    ) -> DynamicFeedbackLinearization:
        """N error poles at −ω_c, ω_c the ideal model's bandwidth by default (any arm).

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
        gains = bandwidth_gains(ideal_model, omega_c, 2 * coupling_depth(plant) + 4)
        return cls(plant, output, ideal_model, gains, sample_time)

    def reset(self, dims: LoopDimensions) -> None:
        """Check the loop's sizes; restart the compensator at ξ(0); forget ẋ_rd.

        Parameters
        ----------
        dims : LoopDimensions
            The sizes of the run.
        """
        require_square_loop(dims, self.name)
        self._period = float(self.sample_time or dims.dt)
        self._command.reset(self._period)
        self._xi, self._u, self._jacobian = self.initial.copy(), None, None
        self.newton_iterations = 0

    def reference(
        self,
        x_m: NDArray[np.float64],
        u_m: NDArray[np.float64],
        command_acceleration: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """q_d and its derivatives up to order N from the ideal model, shape (N + 1, n).

        Parameters
        ----------
        x_m, u_m : numpy.ndarray
            The ideal model's state [x_rm; ẋ_rm] and input [x_rd; ẋ_rd], shape (2n,).
        command_acceleration : numpy.ndarray, optional
            ẍ_rd, shape (n,), rad/s²; zero by default.
        """
        im = self.ideal_model
        return reference_derivatives(im.A, im.B, x_m, u_m, self.order, command_acceleration)

    def flat_map(
        self, jet: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """q_m's jet, ℓ's jet and τ's jet from q's, by back-substitution (module docstring).

        Parameters
        ----------
        jet : numpy.ndarray
            q's Taylor coefficients q⁽ᵏ⁾/k!, k = 0 … N, shape (N + 1, …, n).

        Returns
        -------
        tuple of numpy.ndarray
            The jets of q_m (rad per sᵏ), of ℓ and of τ (N·m per sᵏ); each is exact
            for joint j up to order N − 2 − 2d_j or more (d_j: the chain from j), enough
            for q_m, q̇_m and τ at t = 0 (the first one or two coefficients).
        """
        qm, _ = self._sweep(jet)
        link, motor = self.model(jet, qm)
        L = motor.shape[0]
        return qm, link, motor + self._k * (qm[:L] - jet[:L])

    def _sweep(self, jet: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """q_m's jet by d + 1 sweeps of q_m = q + K⁻¹ℓ(q, q_m), and the last sweep's ℓ."""
        qm, link = jet.copy(), np.zeros(0)
        for _ in range(self.depth + 1):  # joint j is exact after 1 + (its chain) sweeps
            link, _ = self.model(jet, qm)
            qm = jet.copy()
            qm[: link.shape[0]] += link / self._k
        return qm, link

    def _residual(self, jet: NDArray[np.float64], meas: Measurement) -> NDArray[np.float64]:
        """K(q_m(q, …) − q_m), K(q̇_m(q, …) − q̇_m) over a batch of jets, shape (…, 2n)."""
        K, (_, link) = self._k, self._sweep(jet)
        r0 = link[0] - K * (meas.qm - meas.q)
        r1 = link[1] - K * (meas.dqm - meas.dq)
        return np.concatenate((r0, r1), axis=-1)

    def _linearised(
        self, jet: NDArray[np.float64], u: NDArray[np.float64], meas: Measurement
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The residual at u = (q̈, q⃛) and its Jacobian by central differences (one batch)."""
        n = self.plant.n
        h = 1e-4 * (1.0 + np.abs(u))
        eye = np.eye(2 * n)
        trial = np.concatenate(([u], u + h[:, None] * eye, u - h[:, None] * eye))
        batch = np.repeat(jet[:, None], trial.shape[0], axis=1)
        batch[2], batch[3] = trial[:, :n] / 2.0, trial[:, n:] / 6.0
        r = self._residual(batch, meas)
        return r[0], (r[1 : 2 * n + 1] - r[2 * n + 1 :]).T / (2.0 * h)

    def _solve(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """The jet of q at this sample, its top coefficient zero: q̈, q⃛ by Newton's method."""
        N, n, f = self.order, self.plant.n, self._fact
        jet = np.zeros((N + 1, n))
        jet[0], jet[1] = meas.q, meas.dq
        jet[4:N] = self._xi / f[4:N, None]
        u = self._u
        if u is None:  # the reduced model's q̈ as a first guess, q⃛ = 0
            u = np.concatenate((self.plant.link.forward_dynamics(meas.q, meas.dq,
                                                                 self._k * (meas.qm - meas.q)),
                                np.zeros(n)))  # fmt: skip
        J, kept = self._jacobian, 0
        step: NDArray[np.float64] = np.zeros(2 * n)
        for _ in range(_MAX_NEWTON):
            if J is None or kept == CHORD_ITERATIONS:  # a fresh Jacobian at u
                r0, J = self._linearised(jet, u, meas)
                kept = 0
            else:  # the chord: the kept Jacobian
                jet[2], jet[3] = u[:n] / 2.0, u[n:] / 6.0
                r0 = self._residual(jet, meas)
            step = np.asarray(np.linalg.solve(J, r0), dtype=float)
            u = u - step
            kept += 1
            self.newton_iterations += 1
            if np.all(np.abs(step) <= NEWTON_TOLERANCE * (1.0 + np.abs(u))):
                break
        else:
            raise ControllerError(t, self.name, f"Newton's method for (q̈, q⃛) did not "
                                  f"converge in {_MAX_NEWTON} iterations (last step "
                                  f"{np.abs(step).max():.3g})")  # fmt: skip
        self._jacobian = J
        jet[2], jet[3] = u[:n] / 2.0, u[n:] / 6.0
        return jet

    def __call__(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """τ of the flat map at q⁽ᴺ⁾ = v; ξ advanced over the period."""
        N, f = self.order, self._fact
        ref = self.reference(meas.x_m, meas.u_m, self._command.acceleration(meas.u_m))
        jet = self._solve(t, meas)
        rates = jet[:N] * f[:N, None]  # q, q̇, …, q⁽ᴺ⁻¹⁾
        x = rates if self._joint else self._series(jet) * f[:, None]  # x … x⁽ᴺ⁾ at q⁽ᴺ⁾ = 0
        v = ref[N] + np.einsum("k,kj->j", self.gains, ref[:N] - x[:N])
        if not self._joint:  # x⁽ᴺ⁾ = J_y q⁽ᴺ⁾ + d: the joint derivative that gives x⁽ᴺ⁾ = v
            J = self.output.evaluate(self.plant.link, meas.q, meas.dq).jacobian
            v = np.linalg.solve(J, v - x[N])
        jet[N] = v / f[N]
        at = shifted_jet(jet, 0.5 * self._period) if self.predict_hold else jet
        tau = self.flat_map(at)[2][0]  # half a period ahead: the hold's mean (module docstring)
        # ξ and the next guess of (q̈, q⃛): the chain of integrators over T, v held
        T = self._period
        chain = np.concatenate((rates[2:], [v]))  # q̈ … q⁽ᴺ⁾
        ahead = np.array([sum(chain[k + j] * T**j / f[j] for j in range(len(chain) - k))
                          for k in range(len(chain))])  # fmt: skip
        self._xi = ahead[2 : N - 2].copy()
        self._u = np.concatenate((ahead[0], ahead[1]))
        return np.asarray(tau)

    def compiled_law(self) -> DynamicFeedbackLaw:
        """The law's compiled spec (after :meth:`reset`)."""
        im, md, n = self.ideal_model, self.model, self.plant.n
        joint, placement = 0, np.zeros(12)
        if not self._joint:
            joint, offset = self._series.frame
            placement = np.concatenate([np.ravel(offset.rotation), offset.translation])
        return DynamicFeedbackLaw(
            kv=np.zeros(n), nominal=self.plant.link, coupled=md.coupled_tree,
            coupling=("none", "constant", "rotor_bodies").index(md.coupling),
            links=md.links, rotors=md.rotors, S=md.coupling_matrix, Mr=md.rotor_link_inertia,
            rotor_inertia=np.asarray(self.plant.motor.rotor_inertia, float),
            stiffness=self._k, gains=self.gains, depth=self.depth,
            A=np.asarray(im.A, float), B=np.asarray(im.B, float), period=self._period,
            initial=self.initial.ravel(), tolerance=NEWTON_TOLERANCE, max_newton=_MAX_NEWTON,
            chord=CHORD_ITERATIONS, predict_hold=self.predict_hold,
            frame_joint=joint, frame_placement=placement, beta=log_rate_coefficients(),
        )  # fmt: skip

    def restore_compiled(self, state: Mapping[str, Any]) -> None:
        """Take the state a compiled run ended with (:meth:`DynamicFeedbackLaw.restore`).

        Parameters
        ----------
        state : mapping
            ``command_rate``, ``compensator``, ``guess``, ``jacobian`` and
            ``newton_iterations``.
        """
        self._command.restore(state["command_rate"])
        self._xi = np.array(state["compensator"], dtype=float)
        guess, jac = state["guess"], state["jacobian"]
        self._u = None if guess is None else np.array(guess, dtype=float)
        self._jacobian = None if jac is None else np.array(jac, dtype=float)
        self.newton_iterations = int(state["newton_iterations"])

    def describe(self) -> dict[str, Any]:
        """The error dynamics' order, gains and poles, and the model's origin."""
        poles = np.roots([1.0, *self.gains[::-1]])
        return {**super().describe(), "order": self.order, "coupling_depth": self.depth,
                "gains": self.gains.tolist(), "predict_hold": self.predict_hold,
                "poles": [[float(p.real), float(p.imag)] for p in poles],
                "compensator_initial": self.initial.tolist(),
                "model": self.plant.describe()}  # fmt: skip
