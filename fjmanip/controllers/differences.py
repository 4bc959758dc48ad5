"""The differences the model-based laws take: of the command, and along a model path.

The command u_m = [x_rd; ẋ_rd] of the ideal model (7) comes without its acceleration;
:class:`CommandRate` takes ẍ_rd as the difference of the last two commanded rates over the
control period (exact on a piecewise-linear command such as the paper's square, whose
corners it sees as one sample's velocity step; zero at the first call), and
:func:`command_derivatives` gives u̇_m = [ẋ_rd; ẍ_rd] and ü_m = [ẍ_rd; 0], the command's
jerk neglected; :func:`reference_derivatives` carries them through the ideal model to the
reference's derivatives of any order. :func:`central_difference` is the five-point central
difference of a first to third derivative from samples at s = −2h … 2h (truncation O(h⁴)
for the first and second, O(h²) for the third). Exact feedback
linearisation and the integral-manifold correction use them, in both engines alike.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "FIVE_POINT",
    "CommandRate",
    "central_difference",
    "command_derivatives",
    "reference_derivatives",
]

#: The five-point central-difference weights of the first to the third derivative
#: (truncation O(h⁴) for the first two, O(h²) for the third).
FIVE_POINT: dict[int, NDArray[np.float64]] = {
    1: np.array([1.0, -8.0, 0.0, 8.0, -1.0]) / 12.0,
    2: np.array([-1.0, 16.0, -30.0, 16.0, -1.0]) / 12.0,
    3: np.array([-1.0, 2.0, 0.0, -2.0, 1.0]) / 2.0,
}


def central_difference(samples: Sequence[ArrayLike], h: float, order: int) -> NDArray[np.float64]:
    """The ``order``-th derivative at s = 0 from samples at s = −2h, −h, 0, h, 2h.

    Parameters
    ----------
    samples : sequence of array_like
        Five samples of the same shape.
    h : float
        The step.
    order : {1, 2, 3}
        The derivative.
    """
    return np.asarray(np.tensordot(FIVE_POINT[order], np.array(samples), axes=1) / h**order)


def command_derivatives(
    u_m: NDArray[np.float64], acceleration: NDArray[np.float64] | None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """u̇_m = [ẋ_rd; ẍ_rd] and ü_m = [ẍ_rd; 0] of the command u_m = [x_rd; ẋ_rd].

    Parameters
    ----------
    u_m : numpy.ndarray
        The command, shape (2m,).
    acceleration : numpy.ndarray or None
        ẍ_rd, shape (m,); zero when ``None``.
    """
    m = u_m.shape[0] // 2
    acc = np.zeros(m) if acceleration is None else acceleration
    return np.concatenate((u_m[m:], acc)), np.concatenate((acc, np.zeros(m)))


def reference_derivatives(
    A: NDArray[np.float64],
    B: NDArray[np.float64],
    x_m: NDArray[np.float64],
    u_m: NDArray[np.float64],
    order: int,
    command_acceleration: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """q_d and its derivatives up to ``order`` from the ideal model (7), shape (order + 1, n).

    ẋ_m = A x_m + B u_m differentiated along the command's derivatives
    (:func:`command_derivatives`): row 0 is q_d = x_rm, row 1 q̇_d = ẋ_rm, row k ≥ 2 the
    rate rows of x_m's (k − 1)-th derivative.

    Parameters
    ----------
    A, B : numpy.ndarray
        The ideal model's matrices, shape (2n, 2n), of the form (7): A = [0 I; A₂₁ A₂₂],
        B = [0 0; B₂₁ B₂₂] (the position's rate is the rate state).
    x_m, u_m : numpy.ndarray
        The ideal model's state [x_rm; ẋ_rm] and input [x_rd; ẋ_rd], shape (2n,).
    order : int
        The highest derivative, ≥ 1.
    command_acceleration : numpy.ndarray, optional
        ẍ_rd, shape (n,), rad/s²; zero by default.
    """
    n = x_m.shape[0] // 2
    du, ddu = command_derivatives(u_m, command_acceleration)
    rates, d = [x_m[n:]], np.asarray(A @ x_m + B @ u_m)
    for k in range(order - 1):
        rates.append(d[n:])
        d = A @ d + (B @ du if k == 0 else B @ ddu if k == 1 else 0.0)
    return np.array([x_m[:n], *rates])


class CommandRate:
    """ẍ_rd as the difference of the last two commanded rates over the control period."""

    def __init__(self) -> None:
        self.last: NDArray[np.float64] | None = None
        self.period = 0.0

    def reset(self, period: float) -> None:
        """Forget the last rate; take the control period.

        Parameters
        ----------
        period : float
            The control period, s.
        """
        self.last, self.period = None, float(period)

    def acceleration(self, u_m: NDArray[np.float64]) -> NDArray[np.float64] | None:
        """ẍ_rd at this sample (``None`` at the first), and keep this sample's rate.

        Parameters
        ----------
        u_m : numpy.ndarray
            The command [x_rd; ẋ_rd], shape (2m,).
        """
        rate = u_m[u_m.shape[0] // 2 :]
        acc = None if self.last is None else (rate - self.last) / self.period
        self.last = np.array(rate, dtype=float)
        return acc

    def restore(self, last: ArrayLike | None) -> None:
        """Take the last rate a compiled run ended with.

        Parameters
        ----------
        last : array_like or None
            ẋ_rd, shape (m,), or ``None`` before any call.
        """
        self.last = None if last is None else np.array(last, float).ravel()
