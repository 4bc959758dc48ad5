"""An output's Taylor series along the jet of q: x(t) = h(q(t)), every coefficient exact.

For the joint-space output x = q the series is q's own. For a task-space output
(:class:`~fjmanip.outputs.task_space.TaskSpaceOutput`) the frame's world placement is
composed along the chain on Taylor series (:meth:`~fjmanip.robot.taylor.TaylorModel.
placement`): the position rows are its translation's series. The rotation rows are the
rotation vector φ(t) = log(R_refᵀ R(t)); its series follows from φ̇ = J_r⁻¹(φ) ω_b, the
kinematics of the SO(3) logarithm (the rate :class:`~fjmanip.outputs.task_space.
TaskSpaceOutput` evaluates with Pinocchio's ``Jlog3``), with ω_b the body angular velocity
([ω_b]× = Rᵀ Ṙ) and

    J_r⁻¹(φ) = I + ½[φ]× + β(|φ|²)[φ]×²,  β(θ²) = 1/θ² − (1 + cos θ)/(2θ sin θ),

β by its power series Σ_m b_m θ²ᵐ, b_m = (−1)ᵐ B_{2m+2}/(2m + 2)! (B the Bernoulli numbers;
β(0) = 1/12, analytic for θ < 2π, so the chart's regular point φ = 0 is no special case).
Coefficient k + 1 of φ needs the product's coefficient k only, so the series is built one
coefficient at a time from φ(0) = log(R_refᵀ R(0)).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..errors import ParameterError
from ..robot.link_model import LinkModel
from ..robot.taylor import TaylorModel, cross, derivative, series_product
from .base import Output
from .joint_space import JointSpaceOutput
from .task_space import TaskSpaceOutput

__all__ = ["OutputSeries", "log_rate_coefficients"]

_Array = NDArray[np.float64]

#: Terms of β's power series: |φ| < π keeps (|φ|/2π)²ᵐ below 4⁻ᵐ, 2⁻⁶⁰ at m = 30.
_BETA_TERMS = 30


@functools.lru_cache(maxsize=1)
def log_rate_coefficients() -> NDArray[np.float64]:
    """b_m of β(s) = Σ_m b_m sᵐ, s = |φ|² (module docstring), shape (30,).

    The Bernoulli numbers by the Akiyama–Tanigawa recurrence, in exact fractions.
    """
    from fractions import Fraction

    count = 2 * _BETA_TERMS + 3
    row = [Fraction(0)] * count
    bern = []
    for m in range(count):
        row[m] = Fraction(1, m + 1)
        for j in range(m, 0, -1):
            row[j - 1] = j * (row[j - 1] - row[j])
        bern.append(row[0])  # B_m, with B_1 = +1/2 (unused here)
    b = [(-1) ** m * bern[2 * m + 2] / math.factorial(2 * m + 2) for m in range(_BETA_TERMS)]
    out = np.array([float(x) for x in b])
    out.setflags(write=False)
    return out


def _log_series(Re: _Array) -> _Array:
    """φ(t) = log(Re(t)) from the series of Re(t), shape (L, …, 3)."""
    L = Re.shape[0]
    Rd = derivative(Re)  # L − 1 coefficients
    W = series_product(np.swapaxes(Re[:-1], -1, -2), Rd, np.matmul)  # [ω_b]×
    w = np.stack((W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]), axis=-1)
    phi = np.zeros((L, *Re.shape[1:-2], 3))
    flat = Re[0].reshape(-1, 3, 3)
    phi[0] = np.array([pin.log3(np.ascontiguousarray(r)) for r in flat]).reshape(phi[0].shape)
    b = log_rate_coefficients()
    for k in range(L - 1):  # coefficient k + 1 from the product's coefficient k
        p = phi[: k + 1]
        s = series_product(p, p).sum(axis=-1)  # |φ|²
        beta = np.zeros_like(s)
        beta[0] = b[-1]
        for bm in b[-2::-1]:  # Horner in s, on series
            beta = series_product(beta, s)
            beta[0] += bm
        c1 = series_product(p, w[: k + 1], cross)  # φ × ω
        c2 = series_product(p, c1, cross)  # φ × (φ × ω)
        rate = w[: k + 1] + 0.5 * c1 + series_product(beta[..., None], c2)
        phi[k + 1] = rate[k] / (k + 1)
    return phi


class OutputSeries:
    """The Taylor series of a square output along q's jet (module docstring).

    Parameters
    ----------
    output : Output
        Joint space, or a task-space output on the link model.
    link : LinkModel
        The (nominal) link model.
    """

    def __init__(self, output: Output, link: LinkModel) -> None:
        self.output = output
        #: The output frame's joint and placement on the link model (task space).
        self.frame: tuple[int, pin.SE3] = (0, pin.SE3.Identity())
        self._joint = isinstance(output, JointSpaceOutput)
        if not self._joint and not isinstance(output, TaskSpaceOutput):
            raise ParameterError("output", type(output).__name__,
                                 "a JointSpaceOutput or a TaskSpaceOutput")  # fmt: skip
        if not self._joint:
            assert isinstance(output, TaskSpaceOutput)
            model = link.model
            frame = model.frames[link.frame_id(output.frame) if output.frame else
                                 link.frame_id(link.end_effector)]  # fmt: skip
            self._taylor = TaylorModel(model)
            self._parent = int(frame.parentJoint)
            self._offset = pin.SE3(frame.placement)
            self.frame = (self._parent, pin.SE3(self._offset))
            self._rows = output.rows
            self._Rref_T = output.reference_rotation.T.copy()

    def __call__(self, q: _Array) -> _Array:
        """The series of x along that of q, shape (L, …, m).

        Parameters
        ----------
        q : numpy.ndarray
            The jet of q, shape (L, …, n).
        """
        if self._joint:
            return np.array(q)
        R, p = self._taylor.placement(q, self._parent, self._offset)
        if np.all(self._rows < 3):
            return p[..., self._rows]
        phi = _log_series(np.asarray(self._Rref_T @ R))
        return np.concatenate((p, phi), axis=-1)[..., self._rows]
