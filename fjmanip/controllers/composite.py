"""The composite adaptive controllers DSAC (23) and DMSAC (24).

τ = τ_s + τ_f (12) with the fast term τ_f = K_v(q̇ − q̇_m) (19), which damps the
boundary-layer model (16), and the slow term τ_s = J_yᵀ(q) u (20) with

* DSAC (21):  u = K_e e_y + K_x x_m + K_u u_m,
* DMSAC (22): u = K_e e_y,

where every gain is K = K_P + K_I (36)–(38), adapted by the decentralised laws (39),
(40) with the σ-modification (52) (:mod:`fjmanip.controllers.adaptation`).

Nothing here is specific to a robot: J_y is the output's Jacobian (m × n, square),
so the same classes run the paper's two-link arm and any square n-link arm.

**Decoupled axes** (``output_transform``, not in the paper): the laws can act on the
output y' = T y for a constant invertible T (m × m), with everything the adaptation sees
mapped alike: e'_y = T e_y, x'_m and u'_m block by block (the ideal model (7) is the same
on every axis, so x'_m is the ideal model's state for y'), and u = Tᵀ u' so that
τ_s = J_yᵀ u = (T J_y)ᵀ u'. The paper's analysis holds for y' unchanged (T J_y H⁻¹ J_yᵀ Tᵀ
is positive definite where CB is, eq. (32); the zero dynamics are the same). With
T = (J_y H⁻¹ J_yᵀ)^(-1/2) at the design configuration the decentralised gains see
decoupled axes (:func:`fjmanip.design.decoupling`), which a pose output whose position
and orientation rows are strongly coupled needs. ``None`` (identity) is the paper's.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_transform
from ..errors import DimensionError, ParameterError
from .adaptation import DecentralisedGain, expand_compact
from .base import Controller, LoopDimensions, Measurement
from .compiled_law import AdaptiveLaw
from .gains import DMSACGains, DSACGains, expand

__all__ = ["DMSAC", "DSAC", "CompositeAdaptiveController"]


class CompositeAdaptiveController(Controller):
    r"""Shared machinery of DSAC and DMSAC: the stacked adaptive gain, fast term, logs.

    The gains are adapted in the paper's concise form (41)–(44): one gain
    K = [K_e K_x K_u] on the stacked regressor r = [e_y; x_m; u_m] (just K_e and e_y
    for DMSAC), with the decentralised law K_P = Sᵀ diag{S e_y rᵀ} Γ_P (44a) and
    K̇_I = Sᵀ(diag{S e_y rᵀ} Γ_I − diag{σ S K_I}) (53), S the stacked identity. This
    is entry for entry the same as the separate laws (39), (40), (52):

    .. math::

        K_{Pe} = \mathrm{diag}\{e_y e_y^T\}\Gamma_{Pe}, \qquad
        \dot{K}_{Ie} = \mathrm{diag}\{e_y e_y^T\}\Gamma_{Ie} - \sigma_e K_{Ie}
        \qquad (39), (52a)

        K_{Px} = R^T \mathrm{diag}\{R e_y x_m^T\}\Gamma_{Px}, \qquad
        \dot{K}_{Ix} = R^T(\mathrm{diag}\{R e_y x_m^T\}\Gamma_{Ix}
        - \mathrm{diag}\{\sigma_x R K_{Ix}\}) \qquad (40a), (52b)

    and likewise K_u with T and u_m ((40c), (52c)). The torque is the slow term mapped by
    the output Jacobian plus the fast term (eqs. (12), (19), (20)):

    .. math::

        \tau = J_y^T(q)\,u + K_v(\dot{q} - \dot{q}_m)

    Parameters
    ----------
    gains : DSACGains or DMSACGains
        Adaptation rates, leakages and K_v.
    sample_time : float, optional
        Control period, s; the simulation's ``dt`` by default.
    log_every : int, optional
        Keep one logged sample in ``log_every`` (decimation for long runs).
    output_transform : array_like, optional
        T, shape (m, m), invertible: the law acts on y' = T y (module docstring); the
        logged gains are then those of the axes of y', and ``u`` is Tᵀ u'.
    """

    feedforward: bool = False

    def __init__(
        self,
        gains: DSACGains | DMSACGains,
        sample_time: float | None = None,
        log_every: int = 1,
        output_transform: ArrayLike | None = None,
    ) -> None:
        self.gains = gains
        self.sample_time = sample_time
        self.log_every = max(1, int(log_every))
        self.output_transform = as_transform(output_transform)
        self._dims: LoopDimensions | None = None
        self._logs: dict[str, NDArray[np.float64]] = {}
        self._full_logs: dict[str, NDArray[np.float64]] | None = None
        self._k = 0

    # ---------------------------------------------------------------- state
    def reset(self, dims: LoopDimensions) -> None:
        """Zero all integral gains and preallocate the gain logs."""
        if dims.m != dims.n:
            raise DimensionError(
                f"{self.name} loop",
                f"m = n = {dims.n}",
                f"m = {dims.m}",
                "the composite laws need a square system (as many outputs as joints)",
            )
        T = self.output_transform
        if T is not None and T.shape != (dims.m, dims.m):
            raise DimensionError(
                f"{self.name} output_transform", f"({dims.m}, {dims.m})", str(T.shape),
                "one row and one column per output component",
            )  # fmt: skip
        g = self.gains
        m, nm, pm = dims.m, dims.n_m, dims.p_m
        self._kv = expand("kv", g.kv, dims.n)
        parts_p = [expand("gamma_pe", g.gamma_pe, m)]
        parts_i = [expand("gamma_ie", g.gamma_ie, m)]
        parts_s = [expand("sigma_e", g.sigma_e, m)]
        if self.feedforward:
            assert isinstance(g, DSACGains)
            parts_p += [expand("gamma_px", g.gamma_px, nm), expand("gamma_pu", g.gamma_pu, pm)]
            parts_i += [expand("gamma_ix", g.gamma_ix, nm), expand("gamma_iu", g.gamma_iu, pm)]
            parts_s += [expand("sigma_x", g.sigma_x, nm), expand("sigma_u", g.sigma_u, pm)]
        size = sum(p.shape[0] for p in parts_p)
        self.K = DecentralisedGain(
            m,
            size,
            np.concatenate(parts_p),
            np.concatenate(parts_i),
            np.concatenate(parts_s),
            dims.dt,
        )
        self._blocks: tuple[int, ...] = (1, nm // m, pm // m) if self.feedforward else (1,)
        rows = (dims.samples + self.log_every - 1) // self.log_every
        self._logs = {
            "K": np.zeros((rows, m, size // m)),
            "u": np.zeros((rows, m)),
        }
        self._full_logs = None
        self._dims = dims
        self._k = 0

    def _split(self, K_c: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
        """Compact stacked gain (..., m, blocks) → K_e (..., m) and full K_x, K_u."""
        out = {"K_e": K_c[..., 0]}
        if self.feedforward:
            nb = self._blocks[1]
            out["K_x"] = expand_compact(K_c[..., 1 : 1 + nb])
            out["K_u"] = expand_compact(K_c[..., 1 + nb :])
        return out

    def integral_state(self) -> dict[str, NDArray[np.float64]]:
        """The controller's internal state: the integral gains (K_Ie diagonal, K_Ix, K_Iu)."""
        parts = self._split(self.K.K_I_c)
        out = {"K_Ie": np.diag(parts["K_e"])}
        if self.feedforward:
            out["K_Ix"], out["K_Iu"] = parts["K_x"], parts["K_u"]
        return out

    # ---------------------------------------------------------------- compiled
    def compiled_law(self) -> AdaptiveLaw:
        """The law's compiled spec (after :meth:`reset`).

        The adaptive law in compact form (m × blocks, row-major): Γ_P, Tustin's lead and
        gain factors; K_v; and log buffers in the layout of :meth:`log` (diag K_e, the full
        K_x and K_u, u), zero-filled, which the compiled loop fills in place and
        :meth:`log` then returns (:meth:`native_restore` sets the call count and K_I).
        """
        if self._dims is None:
            raise ParameterError("state", None, f"initialised: call {self.name}.reset(dims) first")
        K = self.K
        rows, (m, _), d = self._logs["u"].shape[0], self.K.gamma_p.shape, self._dims
        full = {"K_e": np.zeros((rows, m))}
        if self.feedforward:
            full["K_x"], full["K_u"] = np.zeros((rows, m, d.n_m)), np.zeros((rows, m, d.p_m))
        self._full_logs = {**full, "u": self._logs["u"]}
        return AdaptiveLaw(
            kv=self._kv,
            gamma_p=K.gamma_p,
            lead=np.broadcast_to(K._lead, K.gamma_p.shape),
            gain=np.broadcast_to(K._gain, K.gamma_p.shape),
            logs={"K_e": full["K_e"], "K_x": full.get("K_x"), "K_u": full.get("K_u"),
                  "u": self._logs["u"]},
            every=self.log_every,
            transform=self.output_transform,
        )  # fmt: skip

    def native_restore(
        self, calls: int, K_I_c: NDArray[np.float64], er_prev: NDArray[np.float64] | None
    ) -> None:
        """Take the state a compiled run left: calls made, K_I and the last e rᵀ product.

        Parameters
        ----------
        calls : int
            Controller calls made.
        K_I_c : numpy.ndarray
            The integral gain in compact form, shape (m, blocks).
        er_prev : numpy.ndarray or None
            The last regressor product (None before the first call).
        """
        self._k = int(calls)
        self.K.K_I_c = np.array(K_I_c, float).reshape(self.K.K_I_c.shape)
        self.K._er_prev = None if er_prev is None else np.array(er_prev, float)

    # ---------------------------------------------------------------- law
    def _regressor(
        self, e_y: NDArray[np.float64], x_m: NDArray[np.float64], u_m: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(e', r): the error and regressor [e'; x'_m; u'_m] on the law's axes y' = T y."""
        T = self.output_transform
        e = e_y if T is None else T @ e_y
        if not self.feedforward:
            return e, e
        if T is not None:  # block by block: [x; ẋ] of every axis
            x_m = (x_m.reshape(-1, T.shape[0]) @ T.T).ravel()
            u_m = (u_m.reshape(-1, T.shape[0]) @ T.T).ravel()
        return e, np.concatenate((e, x_m, u_m))

    def _compact(
        self, e_y: NDArray[np.float64], x_m: NDArray[np.float64], u_m: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(e', R_c): the error on the law's axes and the regressor by axis, (m, blocks)."""
        e, r = self._regressor(e_y, x_m, u_m)
        return e, r.reshape(-1, e.shape[0]).T

    def frozen_force(
        self,
        e_y: NDArray[np.float64],
        x_m: NDArray[np.float64],
        u_m: NDArray[np.float64],
        K_I_c: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """The force u of eq. (21) or (22) at another error, reference and K_I; no update.

        K_P = diag{e_y rᵀ}Γ_P (39a), (40a), (40c) is evaluated at the given e_y and r, and
        K_I is the one given (the one the last call left by default). At the last call's
        own arguments this is the u that call returned. The integral-manifold correction
        (:class:`~fjmanip.controllers.CorrectedComposite`) differentiates it along the
        quasi-steady-state flow.

        Parameters
        ----------
        e_y : numpy.ndarray
            Output error, shape (m,).
        x_m, u_m : numpy.ndarray
            Ideal-model state and input, shapes (n_m,) and (p_m,).
        K_I_c : numpy.ndarray, optional
            The integral gain in compact form, shape (m, blocks).

        Returns
        -------
        numpy.ndarray
            u, shape (m,).
        """
        e, R = self._compact(e_y, x_m, u_m)
        K_I = self.K.K_I_c if K_I_c is None else K_I_c
        u = ((e[:, None] * R * self.K.gamma_p + K_I) * R).sum(axis=1)
        T = self.output_transform
        return u if T is None else T.T @ u

    def integral_gain(self) -> NDArray[np.float64]:
        """K_I in compact form, shape (m, blocks): the state :meth:`integral_rate` moves."""
        return self.K.K_I_c.copy()

    def integral_rate(
        self,
        e_y: NDArray[np.float64],
        x_m: NDArray[np.float64],
        u_m: NDArray[np.float64],
        K_I_c: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """K̇_I = diag{e rᵀ}Γ_I − σ K_I of eqs. (39b), (40b), (40d), (52), compact (m, blocks).

        The continuous law the Tustin update integrates.

        Parameters
        ----------
        e_y : numpy.ndarray
            Output error, shape (m,).
        x_m, u_m : numpy.ndarray
            Ideal-model state and input, shapes (n_m,) and (p_m,).
        K_I_c : numpy.ndarray
            The integral gain in compact form, shape (m, blocks).
        """
        e, R = self._compact(e_y, x_m, u_m)
        return np.asarray(e[:, None] * R * self.K.gamma_i - self.K.sigma * K_I_c)

    def slow_force(self, meas: Measurement) -> NDArray[np.float64]:
        """The slow-term control force u of eq. (21) or (22), shape (m,).

        With an ``output_transform`` T the law runs on y' = T y and u = Tᵀ u'.
        """
        T = self.output_transform
        e, r = self._regressor(meas.e_y, meas.x_m, meas.u_m)
        K_c, R_c = self.K.update_compact(e, r)
        k = self._k
        if k % self.log_every == 0:
            self._logs["K"][k // self.log_every] = K_c
        u = (K_c * R_c).sum(axis=1)  # u = K r, eq. (41)
        return u if T is None else T.T @ u

    def __call__(self, t: float, meas: Measurement) -> NDArray[np.float64]:
        """τ = J_yᵀ u + K_v(q̇ − q̇_m), eqs. (19)–(24)."""
        if self._dims is None:
            raise ParameterError("state", None, f"initialised: call {self.name}.reset(dims) first")
        u = self.slow_force(meas)
        tau_s = meas.jacobian.T @ u
        tau_f = self._kv * (meas.dq - meas.dqm)
        k = self._k
        if k % self.log_every == 0:
            i = k // self.log_every
            self._logs["u"][i] = u
        self._k = k + 1
        return tau_s + tau_f

    def log_bytes(self, dims: LoopDimensions) -> int:
        """Bytes of the gain histories and u (diag K_e, the full K_x and K_u, u)."""
        rows = -(-dims.samples // self.log_every)
        per_row = 2 * dims.m + (dims.m * (dims.n_m + dims.p_m) if self.feedforward else 0)
        return 8 * rows * per_row

    def log(self) -> dict[str, NDArray[np.float64]]:
        """Gain histories (diag K_e; K_x, K_u for DSAC) and u per logged sample.

        The two torque terms follow from a result's signals: τ_f = K_v(q̇ − q̇_m) (19)
        and τ_s = τ − τ_f.
        """
        rows = (self._k + self.log_every - 1) // self.log_every
        if self._full_logs is not None:  # a compiled run filled them (see compiled_law)
            return {k: v[:rows] for k, v in self._full_logs.items()}
        out = {k: v[:rows].copy() for k, v in self._logs.items() if k != "K"}
        out.update(self._split(self._logs["K"][:rows]))
        return out

    def describe(self) -> dict[str, Any]:
        """Type, law and gains."""
        return {
            "type": type(self).__name__,
            "name": self.name,
            "sample_time": self.sample_time,
            "log_every": self.log_every,
            "gains": self.gains.to_dict(),
            "output_transform": None
            if self.output_transform is None
            else self.output_transform.tolist(),
        }


class DSAC(CompositeAdaptiveController):
    r"""Composite decentralised simple adaptive control, eq. (23).

    .. math::

        \tau = J_y^T(q)[K_e(t) e_y + K_x(t) x_m + K_u(t) u_m] + K_v(\dot{q} - \dot{q}_m)
        \qquad (23)

    Parameters
    ----------
    gains : DSACGains
        See :func:`fjmanip.paper.paper_dsac_gains` for the paper's set.
    sample_time : float, optional
        Control period, s.
    log_every : int, optional
        Log decimation.
    output_transform : array_like, optional
        T (m × m): act on y' = T y (:class:`CompositeAdaptiveController`).
    """

    feedforward = True
    name = "dsac"

    def __init__(
        self,
        gains: DSACGains,
        sample_time: float | None = None,
        log_every: int = 1,
        output_transform: ArrayLike | None = None,
    ) -> None:
        if not isinstance(gains, DSACGains):
            raise ParameterError(
                "gains", type(gains).__name__, "DSACGains (with the feedforward rates)"
            )
        super().__init__(gains, sample_time, log_every, output_transform)


class DMSAC(CompositeAdaptiveController):
    r"""Composite decentralised modified simple adaptive control, eq. (24).

    .. math::

        \tau = J_y^T(q) K_e(t) e_y + K_v(\dot{q} - \dot{q}_m) \qquad (24)

    Parameters
    ----------
    gains : DMSACGains
        See :func:`fjmanip.paper.paper_dmsac_gains` for the paper's set.
    sample_time : float, optional
        Control period, s.
    log_every : int, optional
        Log decimation.
    output_transform : array_like, optional
        T (m × m): act on y' = T y (:class:`CompositeAdaptiveController`).
    """

    feedforward = False
    name = "dmsac"

    def __init__(
        self,
        gains: DMSACGains,
        sample_time: float | None = None,
        log_every: int = 1,
        output_transform: ArrayLike | None = None,
    ) -> None:
        if not isinstance(gains, DMSACGains):
            raise ParameterError("gains", type(gains).__name__, "DMSACGains")
        super().__init__(gains, sample_time, log_every, output_transform)
