"""The typed specs by which a built-in law hands itself to the compiled loop.

Each law the compiled engine runs (:data:`fjmanip.loop.compiled.COMPILED_CONTROLLERS`)
returns one of these from ``compiled_law()`` after ``reset``: a frozen dataclass of the
law's parameters in the compiled loop's layout (``fjmanip/steppers/_native/loop.hpp``),
which installs itself through its own typed setter of ``_core.Loop`` and hands the state
the run ends with back to the controller. The controller's NumPy ``__call__`` is the same
law on the Python engine and the reference the engine-equivalence tests compare against.

Adding a compiled law: its branch in ``loop.hpp`` and setter in ``module.cpp``, one spec
class here, the controller's ``compiled_law()``, and its class in ``COMPILED_CONTROLLERS``
(the generated test ``tests/steppers/test_builtins_compiled.py`` then asks for an example).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from .._checks import c_float64 as _c
from ..robot.link_model import LinkModel

__all__ = [
    "AdaptiveLaw",
    "CompiledLaw",
    "DynamicFeedbackLaw",
    "FeedbackLinearizationLaw",
    "FixedGainLaw",
    "ManifoldCorrectionSpec",
    "ModelBasedLaw",
    "MotorPDLaw",
    "TorqueFeedbackLaw",
]

#: ``kinematics(link)`` → the compiled kinematics of a nominal model with the output frame.
NominalKinematics = Callable[[LinkModel], Any]


def _c_or_none(a: Any) -> NDArray[np.float64] | None:
    return None if a is None else _c(a)


@dataclass(frozen=True, kw_only=True)
class ManifoldCorrectionSpec:
    """The integral-manifold correction added to a composite law (laws 0 and 1).

    :class:`~fjmanip.controllers.CorrectedComposite`: k⁻¹(J_m L̈_s + K_v L̇_s) along the
    quasi-steady-state flow of the nominal model.

    Parameters
    ----------
    nominal : LinkModel
        The nominal link model.
    stiffness, rotor_inertia : numpy.ndarray
        diag k (N·m/rad) and diag J_m (kg·m²), shape (n,).
    A, B, C : numpy.ndarray
        The ideal model's matrices, shapes (n_m, n_m), (n_m, p_m) and (m, n_m).
    step : float
        The five-point differences' step, s.
    period : float
        The control period the command's acceleration is differenced over, s.
    log : numpy.ndarray
        Zero-filled buffer of the correction per call, shape (samples, n), filled in place.
    gamma_i, sigma : numpy.ndarray, optional
        The adaptive law's Γ_I and σ in compact form, shape (m, blocks): K_I moves by
        K̇_I = diag{e rᵀ}Γ_I − σK_I along the differences (law 0 only).
    """

    nominal: LinkModel
    stiffness: NDArray[np.float64]
    rotor_inertia: NDArray[np.float64]
    A: NDArray[np.float64]
    B: NDArray[np.float64]
    C: NDArray[np.float64]
    step: float
    period: float
    log: NDArray[np.float64]
    gamma_i: NDArray[np.float64] | None = None
    sigma: NDArray[np.float64] | None = None

    def install(self, loop: Any, kinematics: NominalKinematics) -> None:
        """``set_manifold_correction`` with the nominal model's compiled kinematics.

        Parameters
        ----------
        loop : _core.Loop
            The compiled loop (its law already installed).
        kinematics : callable
            Builds the compiled kinematics of the nominal model.
        """
        loop.set_manifold_correction(kinematics(self.nominal), _c(self.stiffness),
                                     _c(self.rotor_inertia), _c(self.A), _c(self.B),
                                     _c(self.C), float(self.step), float(self.period),
                                     self.log, _c_or_none(self.gamma_i),
                                     _c_or_none(self.sigma))  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class CompiledLaw(ABC):
    """What every compiled law carries besides its own parameters.

    Parameters
    ----------
    kv : numpy.ndarray
        The fast-term gain K_v of eq. (19), shape (n,), N·m·s/rad (zeros for laws
        without it).
    gravity : LinkModel, optional
        Add g(q) of this link model (:class:`~fjmanip.controllers.GravityCompensation`).
    correction : ManifoldCorrectionSpec, optional
        Add the integral-manifold correction (laws 0 and 1,
        :class:`~fjmanip.controllers.CorrectedComposite`).
    """

    #: The law's index in ``loop.hpp`` (``LoopConfig.law``).
    code: ClassVar[int]

    kv: NDArray[np.float64]
    gravity: LinkModel | None = None
    correction: ManifoldCorrectionSpec | None = None

    @property
    def blocks(self) -> int:
        """Regressor blocks of an adaptive law (1 for the others)."""
        return 1

    @property
    def log_every(self) -> int:
        """The law's own log decimation (1 unless it logs)."""
        return 1

    @abstractmethod
    def install(self, loop: Any, kinematics: NominalKinematics) -> None:
        """Hand the parameters to the compiled loop through the law's setter.

        Parameters
        ----------
        loop : _core.Loop
            The compiled loop.
        kinematics : callable
            Builds the compiled kinematics of a nominal model (model-based laws).
        """

    def restore(self, controller: Any, state: Mapping[str, Any]) -> None:
        """Hand the state the compiled run ended with back to the controller.

        Parameters
        ----------
        controller : Controller
            The controller that gave this spec.
        state : mapping
            ``_core.Loop.state()``.
        """
        controller.native_restore(state["calls"], None, None)


@dataclass(frozen=True, kw_only=True)
class AdaptiveLaw(CompiledLaw):
    """DSAC and DMSAC, eqs. (19)–(24) with the Tustin adaptation of eqs. (36)–(40), (52).

    Parameters
    ----------
    gamma_p, lead, gain : numpy.ndarray
        Γ_P and the Tustin lead and gain factors in compact form, shape (m, blocks).
    logs : mapping
        Zero-filled log buffers in the controller's layout (``K_e`` (rows, m), ``K_x``
        (rows, m, n_m) and ``K_u`` (rows, m, p_m) or None, ``u`` (rows, m)), filled in
        place by the compiled loop.
    every : int
        Log decimation of the law's signals.
    transform : numpy.ndarray, optional
        The decoupling T of y' = T y, shape (m, m).
    """

    code: ClassVar[int] = 0

    gamma_p: NDArray[np.float64]
    lead: NDArray[np.float64]
    gain: NDArray[np.float64]
    logs: Mapping[str, NDArray[np.float64] | None] = field(default_factory=dict)
    every: int = 1
    transform: NDArray[np.float64] | None = None

    @property
    def blocks(self) -> int:
        """Columns of the compact gains: 1 (DSAC) or 1 + n_m + p_m (DMSAC)."""
        return int(self.gamma_p.shape[1])

    @property
    def log_every(self) -> int:
        """The law's log decimation."""
        return self.every

    def install(self, loop: Any, kinematics: NominalKinematics) -> None:
        """``set_adaptive`` (and ``set_transform`` with a decoupling T)."""
        lg = self.logs
        loop.set_adaptive(_c(self.gamma_p), _c(self.lead), _c(self.gain), lg["K_e"],
                          lg.get("K_x"), lg.get("K_u"), lg["u"])  # fmt: skip
        if self.transform is not None:
            loop.set_transform(_c(self.transform))

    def restore(self, controller: Any, state: Mapping[str, Any]) -> None:
        """The call count, K_I and the last e rᵀ product."""
        er = state["er_prev"]
        controller.native_restore(
            state["calls"], np.asarray(state["K_I"]), None if er is None else np.asarray(er)
        )


@dataclass(frozen=True, kw_only=True)
class FixedGainLaw(CompiledLaw):
    """The fixed-gain composite: eqs. (19)–(21) with constant K_e, K_x, K_u.

    Parameters
    ----------
    K_e : numpy.ndarray
        Shape (m, m).
    K_x, K_u : numpy.ndarray, optional
        Shapes (m, n_m) and (m, p_m).
    """

    code: ClassVar[int] = 1

    K_e: NDArray[np.float64]
    K_x: NDArray[np.float64] | None = None
    K_u: NDArray[np.float64] | None = None

    def install(self, loop: Any, kinematics: NominalKinematics) -> None:
        """``set_fixed``."""
        loop.set_fixed(_c(self.K_e), _c_or_none(self.K_x), _c_or_none(self.K_u))


@dataclass(frozen=True, kw_only=True)
class ModelBasedLaw(CompiledLaw):
    """The model-based composite: computed torque on a nominal model plus K_v.

    Parameters
    ----------
    nominal : LinkModel
        The nominal link model.
    kp, kd : float
        Task-space PD gains, 1/s² and 1/s.
    rotor_inertia : numpy.ndarray
        diag J_m, shape (n,), kg·m².
    A, B : numpy.ndarray
        The ideal model's acceleration rows, shapes (m, n_m) and (m, p_m).
    jdot_step : float
        The forward-difference step of J̇_y q̇, s.
    """

    code: ClassVar[int] = 2

    nominal: LinkModel
    kp: float
    kd: float
    rotor_inertia: NDArray[np.float64]
    A: NDArray[np.float64]
    B: NDArray[np.float64]
    jdot_step: float

    def install(self, loop: Any, kinematics: NominalKinematics) -> None:
        """``set_model_based`` with the nominal model's compiled kinematics."""
        loop.set_model_based(kinematics(self.nominal), float(self.kp), float(self.kd),
                             _c(self.rotor_inertia), _c(self.A), _c(self.B),
                             float(self.jdot_step))  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class MotorPDLaw(CompiledLaw):
    """The motor PD with gravity and its inverse kinematics.

    Parameters
    ----------
    nominal : LinkModel
        The nominal link model.
    kp, kd : numpy.ndarray
        Motor-side PD gains, shape (n,).
    stiffness : numpy.ndarray
        Nominal joint stiffness K, shape (n,), N·m/rad.
    ik : tuple of (float, float, int)
        The inverse kinematics' tolerance, damping and iteration limit.
    """

    code: ClassVar[int] = 3

    nominal: LinkModel
    kp: NDArray[np.float64]
    kd: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    ik: tuple[float, float, int]

    def install(self, loop: Any, kinematics: NominalKinematics) -> None:
        """``set_motor_pd`` with the nominal model's compiled kinematics."""
        tol, damping, iterations = self.ik
        loop.set_motor_pd(kinematics(self.nominal), _c(self.kp), _c(self.kd),
                          _c(self.stiffness), float(tol), float(damping),
                          int(iterations))  # fmt: skip

    def restore(self, controller: Any, state: Mapping[str, Any]) -> None:
        """The inverse kinematics' last q_d (its warm start)."""
        qd = state["q_d"]
        controller.native_restore(state["calls"], None if qd is None else np.asarray(qd), qd)


@dataclass(frozen=True, kw_only=True)
class FeedbackLinearizationLaw(CompiledLaw):
    """Exact feedback linearisation of the reduced model (Spong 1987).

    Parameters
    ----------
    nominal : LinkModel
        The nominal link model.
    gains : numpy.ndarray
        [k₀, k₁, k₂, k₃] of the error dynamics, shape (4,).
    stiffness, rotor_inertia : numpy.ndarray
        diag K (N·m/rad) and diag J_m (kg·m²), shape (n,).
    A, B : numpy.ndarray
        The ideal model's matrices, shapes (n_m, n_m) and (n_m, p_m).
    step : float
        The five-point difference step of h₂, s.
    period : float
        The control period the command's acceleration is differenced over, s.
    """

    code: ClassVar[int] = 4

    nominal: LinkModel
    gains: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    rotor_inertia: NDArray[np.float64]
    A: NDArray[np.float64]
    B: NDArray[np.float64]
    step: float
    period: float

    def install(self, loop: Any, kinematics: NominalKinematics) -> None:
        """``set_feedback_linearization`` with the nominal model's compiled kinematics."""
        loop.set_feedback_linearization(kinematics(self.nominal), _c(self.gains),
                                        _c(self.stiffness), _c(self.rotor_inertia),
                                        _c(self.A), _c(self.B), float(self.step),
                                        float(self.period))  # fmt: skip

    def restore(self, controller: Any, state: Mapping[str, Any]) -> None:
        """The last commanded rate ẋ_rd."""
        last = state["command_rate"]
        controller.native_restore(state["calls"], None if last is None else np.asarray(last), None)


@dataclass(frozen=True, kw_only=True)
class TorqueFeedbackLaw(CompiledLaw):
    """Joint-torque feedback with the passivity-based motor PD (Albu-Schäffer et al. 2007).

    Parameters
    ----------
    nominal : LinkModel
        The nominal link model (g, the inverse kinematics of a task-space reference).
    kp, kd : numpy.ndarray
        K_θ and D_θ, shape (n,).
    stiffness : numpy.ndarray
        Nominal joint stiffness K, shape (n,), N·m/rad.
    inertia_scale, torque_damping : numpy.ndarray
        β of B_θ = β B and D_J, shape (n,).
    period : float
        The control period τ̇_J is differenced over, s.
    iterations : int
        Fixed-point iterations of q̄(θ).
    ik : tuple of (float, float, int)
        The inverse kinematics' tolerance, damping and iteration limit.
    stiffness_x, damping_x : numpy.ndarray, optional
        K_x and D_x, shape (m, m): the Cartesian impedance on x(q̄) in place of the joint
        PD (:class:`~fjmanip.controllers.TorqueFeedbackImpedance`).
    """

    code: ClassVar[int] = 5

    nominal: LinkModel
    kp: NDArray[np.float64]
    kd: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    inertia_scale: NDArray[np.float64]
    torque_damping: NDArray[np.float64]
    period: float
    iterations: int
    ik: tuple[float, float, int]
    stiffness_x: NDArray[np.float64] | None = None
    damping_x: NDArray[np.float64] | None = None

    def install(self, loop: Any, kinematics: NominalKinematics) -> None:
        """``set_torque_feedback`` with the nominal model's compiled kinematics."""
        tol, damping, iterations = self.ik
        loop.set_torque_feedback(kinematics(self.nominal), _c(self.kp), _c(self.kd),
                                 _c(self.stiffness), _c(self.inertia_scale),
                                 _c(self.torque_damping), float(self.period),
                                 int(self.iterations), float(tol), float(damping),
                                 int(iterations), _c_or_none(self.stiffness_x),
                                 _c_or_none(self.damping_x))  # fmt: skip

    def restore(self, controller: Any, state: Mapping[str, Any]) -> None:
        """The inverse kinematics' last q_d and the last torque reading."""
        qd, tj = state["q_d"], state["torque_reading"]
        last = None if qd is None or tj is None else (np.asarray(qd), np.asarray(tj))
        controller.native_restore(state["calls"], last, None)


@dataclass(frozen=True, kw_only=True)
class DynamicFeedbackLaw(CompiledLaw):
    """De Luca's dynamic feedback linearisation of the coupled model (law 6).

    Parameters
    ----------
    nominal : LinkModel
        The nominal link model.
    coupled : pinocchio.Model, optional
        The 2n-body tree of a rotor-body plant (coupling 2); ``None`` otherwise.
    coupling : int
        0 none, 1 the constant S, 2 rotor bodies.
    links, rotors : numpy.ndarray
        The links' and rotors' coordinates in ``coupled``, shape (n,), int32.
    S, Mr : numpy.ndarray
        S and S J_m⁻¹ Sᵀ (or zero) of coupling 1, shape (n, n).
    rotor_inertia, stiffness : numpy.ndarray
        diag J_m (kg·m²) and diag K (N·m/rad), shape (n,).
    gains : numpy.ndarray
        k₀ … k_{N−1}, shape (N,), N = 2·depth + 4.
    depth : int
        The chain depth d.
    A, B : numpy.ndarray
        The ideal model's matrices.
    period : float
        The control period, s.
    initial : numpy.ndarray
        The compensator's start, row by row, shape ((N − 4) n,).
    tolerance : float
        Newton's relative step tolerance.
    max_newton : int
        Newton's iteration limit.
    chord : int
        Iterations with a kept Jacobian before a fresh one.
    predict_hold : bool
        τ of the flat map half a period ahead (the hold's mean).
    frame_joint : int
        The output frame's joint on the nominal links (task space).
    frame_placement : numpy.ndarray
        Its placement there (rotation row-major 9, translation 3).
    beta : numpy.ndarray
        β's power series (:func:`fjmanip.outputs.series.log_rate_coefficients`).
    """

    code: ClassVar[int] = 6

    nominal: LinkModel
    coupled: Any
    coupling: int
    links: NDArray[np.int32]
    rotors: NDArray[np.int32]
    S: NDArray[np.float64]
    Mr: NDArray[np.float64]
    rotor_inertia: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    gains: NDArray[np.float64]
    depth: int
    A: NDArray[np.float64]
    B: NDArray[np.float64]
    period: float
    initial: NDArray[np.float64]
    tolerance: float
    max_newton: int
    chord: int
    predict_hold: bool
    frame_joint: int
    frame_placement: NDArray[np.float64]
    beta: NDArray[np.float64]

    def install(self, loop: Any, kinematics: NominalKinematics) -> None:
        """``set_dynamic_feedback`` with the nominal model's compiled kinematics and trees."""
        from ..steppers.native import native_tree

        coupled = None if self.coupled is None else native_tree(self.coupled)
        loop.set_dynamic_feedback(kinematics(self.nominal), coupled, int(self.coupling),
                                  np.ascontiguousarray(self.links, dtype=np.int32),
                                  np.ascontiguousarray(self.rotors, dtype=np.int32),
                                  _c(self.S), _c(self.Mr), _c(self.rotor_inertia),
                                  _c(self.stiffness), _c(self.gains), int(self.depth),
                                  _c(self.A), _c(self.B), float(self.period),
                                  _c(self.initial), float(self.tolerance),
                                  int(self.max_newton), int(self.chord),
                                  bool(self.predict_hold),
                                  int(self.frame_joint),
                                  _c(self.frame_placement), _c(self.beta))  # fmt: skip

    def restore(self, controller: Any, state: Mapping[str, Any]) -> None:
        """The command rate, the compensator, the next Newton guess and its count."""
        controller.restore_compiled(state)
