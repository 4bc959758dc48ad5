"""Fixed-step integration of the plant between control samples.

The controller holds τ constant over each control period (zero-order hold), so the
plant is integrated over one period with τ fixed by ``substeps`` classical RK4 steps
(global error O(h⁴), h = dt / substeps). Adaptive integrators would restart at every
sample and lose to fixed-step RK4 here.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["rk4_step", "rk4_steps"]

Rhs = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]


def rk4_step(
    f: Rhs, x: NDArray[np.float64], u: NDArray[np.float64], h: float
) -> NDArray[np.float64]:
    """One classical Runge–Kutta step of ẋ = f(x, u) with u held, step h (s)."""
    k1 = f(x, u)
    k2 = f(x + (0.5 * h) * k1, u)
    k3 = f(x + (0.5 * h) * k2, u)
    k4 = f(x + h * k3, u)
    return x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


def rk4_steps(
    f: Rhs, x: NDArray[np.float64], u: NDArray[np.float64], dt: float, substeps: int
) -> NDArray[np.float64]:
    """Integrate over ``dt`` (s) with ``substeps`` RK4 steps, u held (zero-order hold)."""
    h = dt / substeps
    for _ in range(substeps):
        x = rk4_step(f, x, u, h)
    return x
