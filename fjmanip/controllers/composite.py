"""The composite adaptive controllers DSAC (23) and DMSAC (24).

τ = τ_s + τ_f (12) with the fast term τ_f = K_v(q̇ − q̇_m) (19), which damps the
boundary-layer model (16), and the slow term τ_s = J_yᵀ(q) u (20) with

* DSAC (21):  u = K_e e_y + K_x x_m + K_u u_m,
* DMSAC (22): u = K_e e_y,

where every gain is K = K_P + K_I (36)–(38), adapted by the decentralised laws (39),
(40) with the σ-modification (52) (:mod:`fjmanip.controllers.adaptation`).

Nothing here is specific to a robot: J_y is the output's Jacobian (m × n, square),
so the same classes run the paper's two-link arm and any square n-link arm.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import DimensionError, ParameterError
from .adaptation import DecentralisedGain
from .base import Controller, LoopDimensions, Measurement
from .gains import DMSACGains, DSACGains, expand

__all__ = ["DMSAC", "DSAC", "CompositeAdaptiveController"]


class CompositeAdaptiveController(Controller):
    """Shared machinery of DSAC and DMSAC: fast term, K_e, logs.

    Parameters
    ----------
    gains : DSACGains or DMSACGains
        Adaptation rates, leakages and K_v.
    sample_time : float, optional
        Control period, s; the simulation's ``dt`` by default.
    log_every : int, optional
        Keep one logged sample in ``log_every`` (decimation for long runs).
    """

    feedforward: bool = False

    def __init__(
        self,
        gains: DSACGains | DMSACGains,
        sample_time: float | None = None,
        log_every: int = 1,
    ) -> None:
        self.gains = gains
        self.sample_time = sample_time
        self.log_every = max(1, int(log_every))
        self._dims: LoopDimensions | None = None
        self._logs: dict[str, NDArray[np.float64]] = {}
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
        g = self.gains
        m, dt = dims.m, dims.dt
        self._kv = expand("kv", g.kv, dims.n)
        self.K_e = DecentralisedGain(
            m,
            m,
            expand("gamma_pe", g.gamma_pe, m),
            expand("gamma_ie", g.gamma_ie, m),
            expand("sigma_e", g.sigma_e, m),
            dt,
        )
        rows = (dims.samples + self.log_every - 1) // self.log_every
        self._logs = {
            "K_e": np.zeros((rows, m)),
            "u": np.zeros((rows, m)),
            "tau_s": np.zeros((rows, dims.n)),
            "tau_f": np.zeros((rows, dims.n)),
        }
        if self.feedforward:
            assert isinstance(g, DSACGains)
            self.K_x = DecentralisedGain(
                m,
                dims.n_m,
                expand("gamma_px", g.gamma_px, dims.n_m),
                expand("gamma_ix", g.gamma_ix, dims.n_m),
                expand("sigma_x", g.sigma_x, dims.n_m),
                dt,
            )
            self.K_u = DecentralisedGain(
                m,
                dims.p_m,
                expand("gamma_pu", g.gamma_pu, dims.p_m),
                expand("gamma_iu", g.gamma_iu, dims.p_m),
                expand("sigma_u", g.sigma_u, dims.p_m),
                dt,
            )
            self._logs["K_x"] = np.zeros((rows, m, dims.n_m))
            self._logs["K_u"] = np.zeros((rows, m, dims.p_m))
        self._dims = dims
        self._k = 0

    def integral_state(self) -> dict[str, NDArray[np.float64]]:
        """The controller's internal state: the integral gains K_I (copies)."""
        out = {"K_Ie": self.K_e.K_I.copy()}
        if self.feedforward:
            out["K_Ix"] = self.K_x.K_I.copy()
            out["K_Iu"] = self.K_u.K_I.copy()
        return out

    # ---------------------------------------------------------------- law
    def slow_force(self, meas: Measurement) -> NDArray[np.float64]:
        """The slow-term control force u of eq. (21) or (22), shape (m,)."""
        e = meas.e_y
        Ke = self.K_e.update(e, e)
        u = Ke @ e
        k = self._k
        if k % self.log_every == 0:
            self._logs["K_e"][k // self.log_every] = np.diag(Ke)
        if self.feedforward:
            Kx = self.K_x.update(e, meas.x_m)
            Ku = self.K_u.update(e, meas.u_m)
            u = u + Kx @ meas.x_m + Ku @ meas.u_m
            if k % self.log_every == 0:
                self._logs["K_x"][k // self.log_every] = Kx
                self._logs["K_u"][k // self.log_every] = Ku
        return u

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
            self._logs["tau_s"][i] = tau_s
            self._logs["tau_f"][i] = tau_f
        self._k = k + 1
        return tau_s + tau_f

    def log(self) -> dict[str, NDArray[np.float64]]:
        """Gain histories (diag K_e; K_x, K_u for DSAC), u, τ_s and τ_f per logged sample."""
        rows = (self._k + self.log_every - 1) // self.log_every
        return {k: v[:rows].copy() for k, v in self._logs.items()}

    def describe(self) -> dict[str, Any]:
        """Type, law and gains."""
        return {
            "type": type(self).__name__,
            "name": self.name,
            "sample_time": self.sample_time,
            "log_every": self.log_every,
            "gains": self.gains.to_dict(),
        }


class DSAC(CompositeAdaptiveController):
    """Composite decentralised simple adaptive control, eq. (23).

    τ = J_yᵀ [K_e e_y + K_x x_m + K_u u_m] + K_v(q̇ − q̇_m).

    Parameters
    ----------
    gains : DSACGains
        See :func:`fjmanip.presets.paper_dsac_gains` for the paper's set.
    sample_time : float, optional
        Control period, s.
    log_every : int, optional
        Log decimation.
    """

    feedforward = True
    name = "dsac"

    def __init__(
        self, gains: DSACGains, sample_time: float | None = None, log_every: int = 1
    ) -> None:
        if not isinstance(gains, DSACGains):
            raise ParameterError(
                "gains", type(gains).__name__, "DSACGains (with the feedforward rates)"
            )
        super().__init__(gains, sample_time, log_every)


class DMSAC(CompositeAdaptiveController):
    """Composite decentralised modified simple adaptive control, eq. (24).

    τ = J_yᵀ K_e e_y + K_v(q̇ − q̇_m).

    Parameters
    ----------
    gains : DMSACGains
        See :func:`fjmanip.presets.paper_dmsac_gains` for the paper's set.
    sample_time : float, optional
        Control period, s.
    log_every : int, optional
        Log decimation.
    """

    feedforward = False
    name = "dmsac"

    def __init__(
        self, gains: DMSACGains, sample_time: float | None = None, log_every: int = 1
    ) -> None:
        if not isinstance(gains, DMSACGains):
            raise ParameterError("gains", type(gains).__name__, "DMSACGains")
        super().__init__(gains, sample_time, log_every)
