"""The flexible-joint plant: state, forward dynamics and energy.

State layout (shape (4n,)): x = [q, q̇, q_m, q̇_m] with link angles q, link rates q̇,
motor angles q_m and motor rates q̇_m (rad, rad/s). Input: motor torque τ (N·m, (n,)).

Dynamics, by the motor layer's coupling mode (:mod:`fjmanip.motor`):

* ``"none"`` — eqs. (1)–(2) with friction and gravity when present::

      M(q)q̈ + C(q, q̇)q̇ + g(q) + f(q̇) − L(δ) = 0,   J_m q̈_m + L(δ) = τ

  with δ = q_m − q and L the stiffness model's torque; q̈ by one ABA call.
* ``"constant"`` — eqs. (A1)–(A2)::

      M q̈ + S q̈_m + C q̇ + g + f(q̇) − L(δ) = 0,   Sᵀ q̈ + J_m q̈_m + L(δ) = τ

  solved by block elimination (Schur complement M − S J_m⁻¹ Sᵀ).
* ``"rotor_bodies"`` — the exact 2n-body tree, one ABA call.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ._checks import as_vector
from .coupling import constant_coupling_matrix, rotor_body_model
from .errors import DimensionError
from .friction import NoFriction
from .link_model import LinkModel
from .motor import MotorLayer
from .stiffness import LinearStiffness

__all__ = ["FlexibleJointPlant"]


class FlexibleJointPlant:
    """A flexible-joint arm: link model plus motor layer.

    Parameters
    ----------
    link : LinkModel
        Rigid link dynamics (Pinocchio).
    motor : MotorLayer
        Rotors, springs, friction and coupling; ``motor.n`` must equal ``link.n``.
    name : str, optional
        Label for results (e.g. ``"nominal"``).
    """

    def __init__(self, link: LinkModel, motor: MotorLayer, name: str = "") -> None:
        if motor.n != link.n:
            raise DimensionError(
                "motor layer",
                (link.n,),
                (motor.n,),
                f"the robot {link.name!r} has {link.n} joints; give one rotor inertia and "
                "one stiffness per joint",
            )
        self.link = link
        self.motor = motor
        self.name = name
        n = link.n
        self._n = n
        self._jm = np.array(motor.rotor_inertia)
        self._inv_jm = 1.0 / self._jm
        self._S = np.zeros((n, n))
        self._Mr = np.zeros((n, n))
        self._aug: pin.Model | None = None
        if motor.coupling == "constant":
            self._S = constant_coupling_matrix(link, self._jm)
            if motor.rotor_on_link_inertia:
                self._Mr = (self._S * self._inv_jm) @ self._S.T
        elif motor.coupling == "rotor_bodies":
            self._aug, self._li, self._ri = rotor_body_model(link, self._jm)
            self._aug_data = self._aug.createData()
            self._qa = np.zeros(2 * n)
            self._va = np.zeros(2 * n)
            self._ta = np.zeros(2 * n)
        self._model = link.model
        self._data = self._model.createData()
        self._zero = np.zeros(n)
        self._stiff = motor.stiffness
        self._fric = motor.friction
        self._has_friction = not isinstance(motor.friction, NoFriction)

    # ---------------------------------------------------------------- structure
    @property
    def n(self) -> int:
        """Number of joints."""
        return self._n

    @property
    def state_size(self) -> int:
        """Size of the state vector, 4n."""
        return 4 * self._n

    @property
    def coupling_matrix(self) -> NDArray[np.float64]:
        """The constant S of eq. (A1)–(A2), shape (n, n); zero for ``"none"``.

        For ``"rotor_bodies"`` S depends on q; see :meth:`inertia_matrix`.
        """
        return self._S.copy()

    def split(self, x: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Views (q, q̇, q_m, q̇_m) of a state vector, each of shape (n,)."""
        n = self._n
        return x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]

    def initial_state(
        self,
        q0: ArrayLike,
        dq0: ArrayLike | None = None,
        qm0: ArrayLike | None = None,
        dqm0: ArrayLike | None = None,
    ) -> NDArray[np.float64]:
        """Assemble and validate a state vector; q_m defaults to q (no deflection)."""
        n = self._n
        q = as_vector("q0", q0, n)
        dq = np.zeros(n) if dq0 is None else as_vector("dq0", dq0, n)
        qm = q.copy() if qm0 is None else as_vector("qm0", qm0, n)
        dqm = np.zeros(n) if dqm0 is None else as_vector("dqm0", dqm0, n)
        return np.concatenate([q, dq, qm, dqm])

    def check_state(self, x: ArrayLike) -> NDArray[np.float64]:
        """Validate a state vector's shape and finiteness."""
        return as_vector("state", x, self.state_size)

    # ---------------------------------------------------------------- dynamics
    def accelerations(
        self,
        q: NDArray[np.float64],
        dq: NDArray[np.float64],
        qm: NDArray[np.float64],
        dqm: NDArray[np.float64],
        tau: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Link and motor accelerations (q̈, q̈_m), each shape (n,), rad/s²."""
        L, tl = self._spring_torques(q, dq, qm)
        coupling = self.motor.coupling
        if coupling == "none":
            ddq = np.array(pin.aba(self._model, self._data, q, dq, tl))
            ddqm = (tau - L) * self._inv_jm
            return ddq, ddqm
        if coupling == "constant":
            M = pin.crba(self._model, self._data, q)
            M = np.triu(M) + np.triu(M, 1).T + self._Mr
            b1 = tl - pin.rnea(self._model, self._data, q, dq, self._zero)
            b2 = tau - L
            S = self._S
            SJ = S * self._inv_jm
            ddq = np.linalg.solve(M - SJ @ S.T, b1 - SJ @ b2)
            ddqm = (b2 - S.T @ ddq) * self._inv_jm
            return ddq, ddqm
        li, ri, qa, va, ta = self._li, self._ri, self._qa, self._va, self._ta
        qa[li], qa[ri], va[li], va[ri], ta[li], ta[ri] = q, qm, dq, dqm, tl, tau - L
        a = pin.aba(self._aug, self._aug_data, qa, va, ta)
        return a[li], a[ri]

    def _spring_torques(
        self, q: NDArray[np.float64], dq: NDArray[np.float64], qm: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(L, L − f(q̇)): the spring torque and the net elastic torque on the links."""
        L = self._stiff.torque(qm - q)
        return L, (L - self._fric.torque(dq) if self._has_friction else L)

    def acceleration_kernel(
        self, z: NDArray[np.float64]
    ) -> Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]:
        """A fast ``acc(τ, out) -> [q̈; q̈_m]`` at the state held in the buffer ``z``.

        Parameters
        ----------
        z : numpy.ndarray
            A state buffer in the integrator's order [q, q_m, q̇, q̇_m], shape (4n,),
            float64 and contiguous. The kernel keeps views into it and reads the state
            afresh at every call: the caller writes each new state into ``z`` in place.

        Returns
        -------
        callable
            ``acc(tau, out)``: τ of shape (n,) N·m; writes [q̈; q̈_m] (rad/s², shape
            (2n,)) into ``out`` and returns it.

        Notes
        -----
        Specialised once per plant, with preallocated intermediates and no per-call
        slicing of the state. The reduced model with a linear spring and no friction is
        the common fast case (one ABA call and four small in-place vector operations);
        the results equal :meth:`accelerations` to rounding.
        """
        n = self._n
        if (
            not isinstance(z, np.ndarray)
            or z.shape != (4 * n,)
            or z.dtype != np.float64
            or not z.flags.c_contiguous
        ):
            raise DimensionError(
                "state buffer z",
                (4 * n,),
                getattr(z, "shape", None),
                "give a contiguous float64 array in the order [q, q_m, dq, dq_m]",
            )
        q, qm, dq, dqm = z[:n], z[n : 2 * n], z[2 * n : 3 * n], z[3 * n :]
        inv_jm = self._inv_jm
        aba = pin.aba
        sub, mul = np.subtract, np.multiply
        coupling = self.motor.coupling

        if (
            coupling == "none"
            and isinstance(self._stiff, LinearStiffness)
            and not self._has_friction
        ):
            model, data = self._model, self._data
            kk = np.array(self._stiff.k)
            d = np.empty(n)
            L = np.empty(n)

            def acc_fast(tau: NDArray[np.float64], out: NDArray[np.float64]) -> NDArray[np.float64]:
                sub(qm, q, out=d)
                mul(d, kk, out=L)
                out[:n] = aba(model, data, q, dq, L)
                am = out[n:]
                sub(tau, L, out=am)
                mul(am, inv_jm, out=am)
                return out

            return acc_fast

        spring_torques = self._spring_torques
        if coupling in ("none", "constant"):
            # (A1)-(A2) by block elimination: (M - S Jm^-1 S^T) q'' = b1 - S Jm^-1 b2. The
            # Schur complement differs from M by a constant rotor-axial inertia on the
            # carrying links, so one ABA call on a model carrying that change solves it.
            model = self.solver_model()
            data = model.createData()
            ST = np.ascontiguousarray(self._S.T)
            SJ = self._S * inv_jm
            coupled = coupling == "constant"

            def acc(tau: NDArray[np.float64], out: NDArray[np.float64]) -> NDArray[np.float64]:
                L, tl = spring_torques(q, dq, qm)
                b2 = tau - L
                if coupled:
                    ddq = aba(model, data, q, dq, tl - SJ @ b2)
                    out[:n] = ddq
                    out[n:] = (b2 - ST @ ddq) * inv_jm
                else:
                    out[:n] = aba(model, data, q, dq, tl)
                    out[n:] = b2 * inv_jm
                return out

            return acc

        aug, aug_data, li, ri = self._aug, self._aug_data, self._li, self._ri
        ta = np.empty(2 * n)
        qa = np.empty(2 * n)
        va = np.empty(2 * n)

        def acc_rotors(tau: NDArray[np.float64], out: NDArray[np.float64]) -> NDArray[np.float64]:
            L, tl = spring_torques(q, dq, qm)
            qa[li], qa[ri], va[li], va[ri] = q, qm, dq, dqm
            ta[li], ta[ri] = tl, tau - L
            a = aba(aug, aug_data, qa, va, ta)
            out[:n], out[n:] = a[li], a[ri]
            return out

        return acc_rotors

    def solver_model(self) -> pin.Model:
        """The Pinocchio model whose ABA gives the accelerations (a copy).

        The link model (coupling ``"none"``), the link model carrying the constant
        Schur-complement change (``"constant"``, see :meth:`acceleration_kernel`), or the
        2n-joint rotor-body tree (``"rotor_bodies"``, with coordinates placed by
        :meth:`rotor_indices`).
        """
        if self.motor.coupling == "rotor_bodies":
            assert self._aug is not None
            return pin.Model(self._aug)
        return self._schur_model()

    def rotor_indices(self) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """Positions of q_j and q_mj in the rotor-body tree's vectors, each (n,).

        Empty arrays unless the coupling is ``"rotor_bodies"``.
        """
        if self.motor.coupling != "rotor_bodies":
            return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
        return self._li.copy(), self._ri.copy()

    def _schur_model(self) -> pin.Model:
        """The link model with M replaced by M + M_r − S J_m⁻¹ Sᵀ (constant change).

        Rotor j (axial inertia J_mj about joint j's axis a_j) contributes
        J_mj a_j a_jᵀ to the body carrying it; the paper's variant (M alone) removes
        that from the Schur complement, the consistent one (M + M_r) leaves M.
        """
        model = pin.Model(self._model)
        if self.motor.coupling != "constant" or self.motor.rotor_on_link_inertia:
            return model
        src = self._model
        q0 = np.zeros(self._n)
        axes_world = self.link.joint_axes_world(q0)
        data = src.createData()
        pin.forwardKinematics(src, data, q0)
        for j in range(1, src.njoints):
            parent = int(src.parents[j])
            if parent == 0:
                continue  # a rotor on the fixed base couples with no link
            # the axis in the parent body's frame at q = 0 (parallel axes: any q)
            a = np.array(data.oMi[parent].rotation).T @ axes_world[j - 1]
            Y = model.inertias[parent]
            I_new = np.array(Y.inertia) - self._jm[j - 1] * np.outer(a, a)
            model.inertias[parent] = pin.Inertia(Y.mass, np.array(Y.lever), I_new)
        return model

    def rhs(self, x: NDArray[np.float64], tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """Time derivative of the state, shape (4n,)."""
        n = self._n
        q, dq, qm, dqm = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
        ddq, ddqm = self.accelerations(q, dq, qm, dqm, tau)
        out = np.empty(4 * n)
        out[:n] = dq
        out[n : 2 * n] = ddq
        out[2 * n : 3 * n] = dqm
        out[3 * n :] = ddqm
        return out

    def inertia_matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Full inertia matrix of the coupled system in (q̇, q̇_m), shape (2n, 2n)."""
        n = self._n
        if self._aug is not None:
            qa = np.zeros(2 * n)
            qa[self._li] = q
            Ma = pin.crba(self._aug, self._aug_data, qa)
            Ma = np.triu(Ma) + np.triu(Ma, 1).T
            idx = np.concatenate([self._li, self._ri])
            return Ma[np.ix_(idx, idx)]
        out = np.zeros((2 * n, 2 * n))
        out[:n, :n] = self.link.mass_matrix(q) + self._Mr
        out[:n, n:] = self._S
        out[n:, :n] = self._S.T
        out[n:, n:] = np.diag(self._jm)
        return out

    def rigid_acceleration(
        self, q: NDArray[np.float64], dq: NDArray[np.float64], tau: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Quasi-steady-state (rigid) model acceleration, eqs. (13)–(14).

        H(q)q̈ + C(q, q̇)q̇ + g(q) = τ with H = M + J_m (k → ∞ limit of eqs. (1)–(2)).
        """
        H = self.link.mass_matrix(q) + np.diag(self._jm)
        return np.asarray(np.linalg.solve(H, tau - self.link.nonlinear_effects(q, dq)), float)

    # ---------------------------------------------------------------- energy
    def kinetic_energy(self, x: NDArray[np.float64]) -> float:
        """Kinetic energy of links and rotors (J)."""
        q, dq, _, dqm = self.split(x)
        v = np.concatenate([dq, dqm])
        return 0.5 * float(v @ self.inertia_matrix(q) @ v)

    def potential_energy(self, x: NDArray[np.float64]) -> float:
        """Spring potential energy plus gravity potential of the links (J)."""
        q, _, qm, _ = self.split(x)
        e = self._stiff.potential(qm - q)
        if np.any(self.link.gravity != 0.0):
            e += float(pin.computePotentialEnergy(self._model, self._data, q))
        return e

    def energy(self, x: ArrayLike) -> float:
        """Total mechanical energy, kinetic + potential (J)."""
        xv = self.check_state(x)
        return self.kinetic_energy(xv) + self.potential_energy(xv)

    # ---------------------------------------------------------------- metadata
    def describe(self) -> dict[str, Any]:
        """A JSON-serialisable description of the plant's parameters."""
        st = self._stiff
        fr = self._fric
        return {
            "name": self.name,
            "robot": self.link.name,
            "joints": self.link.joint_names,
            "end_effector": self.link.end_effector,
            "gravity": self.link.gravity.tolist(),
            "rotor_inertia": self._jm.tolist(),
            "coupling": self.motor.coupling,
            "rotor_on_link_inertia": self.motor.rotor_on_link_inertia,
            "stiffness": {"model": type(st).__name__, **_fields(st)},
            "friction": {"model": type(fr).__name__, **_fields(fr)},
        }


def _fields(obj: object) -> dict[str, Any]:
    from dataclasses import fields, is_dataclass

    if not is_dataclass(obj):
        return {}
    out: dict[str, Any] = {}
    for f in fields(obj):
        v = getattr(obj, f.name)
        out[f.name] = v.tolist() if isinstance(v, np.ndarray) else v
    return out
