"""Validated parameter sets of the composite adaptive controllers (Sec. VI).

Each Γ and σ is diagonal (Sec. V.C) and given by its diagonal: a scalar (the same for
every entry) or a vector of the block's size. Sizes are checked against the loop
(m, n_m, p_m, n) when a run starts.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector, readonly
from ..errors import DimensionError, ParameterError

__all__ = ["DMSACGains", "DSACGains", "expand"]


def _diag(name: str, value: Any, strict: bool = False) -> NDArray[np.float64]:
    a = np.atleast_1d(as_vector(name, np.atleast_1d(np.asarray(value, float))))
    if np.any(a < 0) or (strict and np.any(a == 0)):
        raise ParameterError(name, a.tolist(), "> 0" if strict else ">= 0")
    return readonly(a)


def expand(name: str, diag: NDArray[np.float64], size: int) -> NDArray[np.float64]:
    """Broadcast a stored diagonal to ``size`` entries, or raise if it cannot."""
    if diag.shape[0] == 1:
        return np.full(size, float(diag[0]))
    if diag.shape[0] != size:
        raise DimensionError(name, (size,), diag.shape, "give a scalar or one entry per axis")
    return np.array(diag)


@dataclass(frozen=True, init=False, eq=False)
class DMSACGains:
    """Gains of the DMSAC composite law (24) with adaptation (39), (52a).

    Parameters
    ----------
    gamma_pe : float or array_like
        diag Γ_Pe (m entries), proportional adaptation rate of K_e, ≥ 0.
    gamma_ie : float or array_like
        diag Γ_Ie (m entries), integral adaptation rate of K_e, ≥ 0.
    sigma_e : float or array_like
        diag σ_e (m entries), leakage of K_Ie, 1/s, ≥ 0.
    kv : float or array_like
        diag K_v (n entries), fast-term damping (19), N·m·s/rad, ≥ 0.
    """

    gamma_pe: NDArray[np.float64]
    gamma_ie: NDArray[np.float64]
    sigma_e: NDArray[np.float64]
    kv: NDArray[np.float64]

    def __init__(
        self, gamma_pe: ArrayLike, gamma_ie: ArrayLike, sigma_e: ArrayLike, kv: ArrayLike
    ) -> None:
        for f, v in (
            ("gamma_pe", gamma_pe),
            ("gamma_ie", gamma_ie),
            ("sigma_e", sigma_e),
            ("kv", kv),
        ):
            object.__setattr__(self, f, _diag(f, v))

    def to_dict(self) -> dict[str, list[float]]:
        """Diagonals as lists."""
        return {f.name: np.asarray(getattr(self, f.name)).tolist() for f in fields(self)}


@dataclass(frozen=True, init=False, eq=False)
class DSACGains:
    """Gains of the DSAC composite law (23) with adaptation (39), (40), (52).

    Parameters
    ----------
    gamma_pe, gamma_ie : float or array_like
        diag Γ_Pe, Γ_Ie (m entries), ≥ 0.
    gamma_px, gamma_ix : float or array_like
        diag Γ_Px, Γ_Ix (n_m entries), adaptation rates of K_x, ≥ 0.
    gamma_pu, gamma_iu : float or array_like
        diag Γ_Pu, Γ_Iu (p_m entries), adaptation rates of K_u, ≥ 0.
    sigma_e, sigma_x, sigma_u : float or array_like
        Leakages of K_Ie (m), K_Ix (n_m) and K_Iu (p_m), 1/s, ≥ 0 (eq. (52)).
    kv : float or array_like
        diag K_v (n entries), N·m·s/rad, ≥ 0.
    """

    gamma_pe: NDArray[np.float64]
    gamma_ie: NDArray[np.float64]
    gamma_px: NDArray[np.float64]
    gamma_ix: NDArray[np.float64]
    gamma_pu: NDArray[np.float64]
    gamma_iu: NDArray[np.float64]
    sigma_e: NDArray[np.float64]
    sigma_x: NDArray[np.float64]
    sigma_u: NDArray[np.float64]
    kv: NDArray[np.float64]

    def __init__(
        self,
        gamma_pe: ArrayLike,
        gamma_ie: ArrayLike,
        gamma_px: ArrayLike,
        gamma_ix: ArrayLike,
        gamma_pu: ArrayLike,
        gamma_iu: ArrayLike,
        sigma_e: ArrayLike,
        sigma_x: ArrayLike,
        sigma_u: ArrayLike,
        kv: ArrayLike,
    ) -> None:
        values = locals()
        for f in (
            "gamma_pe",
            "gamma_ie",
            "gamma_px",
            "gamma_ix",
            "gamma_pu",
            "gamma_iu",
            "sigma_e",
            "sigma_x",
            "sigma_u",
            "kv",
        ):
            object.__setattr__(self, f, _diag(f, values[f]))

    def to_dict(self) -> dict[str, list[float]]:
        """Diagonals as lists."""
        return {f.name: np.asarray(getattr(self, f.name)).tolist() for f in fields(self)}
