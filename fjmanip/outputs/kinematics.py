"""Inverse kinematics of an output's position part (damped least squares)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_vector
from ..errors import WorkspaceError
from ..robot.link_model import LinkModel, reach
from .base import Output

__all__ = ["inverse_kinematics"]


def inverse_kinematics(
    link: LinkModel,
    output: Output,
    target: ArrayLike,
    q_seed: ArrayLike | None = None,
    *,
    tol: float = 1e-12,
    max_iter: int = 200,
    damping: float = 1e-6,
) -> NDArray[np.float64]:
    """Solve x(q) = target by damped least squares (Levenberg–Marquardt).

    Parameters
    ----------
    link : LinkModel
        The arm.
    output : Output
        Gives x(q) and J_y(q).
    target : array_like
        Desired x, shape (m,).
    q_seed : array_like, optional
        Start of the iteration, shape (n,); chooses the branch (elbow up/down).
        Defaults to 0.5 rad on every joint.
    tol : float, optional
        Convergence tolerance on ‖x(q) − target‖.
    max_iter : int, optional
        Iteration cap.
    damping : float, optional
        Levenberg–Marquardt damping λ².

    Returns
    -------
    numpy.ndarray
        q of shape (n,).

    Raises
    ------
    WorkspaceError
        If the iteration does not reach the target (out of reach or singular).
    """
    x_t = as_vector("target", target, output.dim)
    q = np.full(link.n, 0.5) if q_seed is None else as_vector("q_seed", q_seed, link.n).copy()
    zero = np.zeros(link.n)
    err = np.inf
    lam = damping
    for _ in range(max_iter):
        s = output.evaluate(link, q, zero)
        r = x_t - s.x
        err = float(np.linalg.norm(r))
        if err < tol:
            return q
        J = s.jacobian
        dq = J.T @ np.linalg.solve(J @ J.T + lam * np.eye(output.dim), r)
        q_new = q + dq
        if np.linalg.norm(x_t - output.position(link, q_new)) < err:
            q, lam = q_new, max(lam * 0.1, 1e-14)
        else:
            lam *= 10.0
    raise WorkspaceError(
        x_t.tolist(),
        f"inverse kinematics did not converge (residual {err:.3g} after {max_iter} "
        "iterations); the point is out of reach or at a singularity",
        reach=reach(link),
    )
