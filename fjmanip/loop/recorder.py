"""The recorder of a run: the logged arrays, filled sample by sample."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..outputs.base import OutputSample
from ..result.result import SimulationResult

__all__ = ["Recorder"]


class Recorder:
    """Preallocated logs of a run: one row per ``log_every`` samples.

    Parameters
    ----------
    n, m : int
        Joints and outputs.
    samples : int
        Control samples of the run.
    log_every : int
        Keep one sample in ``log_every``.
    alpha : float
        The output's α (y = α x + ẋ is derived from the logged x, ẋ).
    reference : tuple of numpy.ndarray
        (t, u_m, x_m, y_m) of every sample, shapes (N,), (N, p_m), (N, n_m), (N, m).
    state_size : int, optional
        Size of the plant state: 4n (default), 4n + 13 for a free-floating base, whose
        pose and twist are then logged as ``base_pose`` and ``base_twist``.
    """

    def __init__(
        self,
        n: int,
        m: int,
        samples: int,
        log_every: int,
        alpha: float,
        reference: tuple[NDArray[np.float64], ...],
        state_size: int | None = None,
    ) -> None:
        rows = -(-samples // log_every)
        self.log_every = log_every
        self._n = n
        self._alpha = alpha
        self._t, self._U, self._XM, self._YM = reference
        self.z = np.zeros((rows, state_size or 4 * n))  # states [q, q_m, q̇, q̇_m(, base)]
        self.tau = np.zeros((rows, n))
        self.x = np.zeros((rows, m))  # output position part
        self.xdot = np.zeros((rows, m))  # and its rate
        self.ee = np.zeros((rows, 3))

    def record(
        self, k: int, z: NDArray[np.float64], s: OutputSample, tau: NDArray[np.float64]
    ) -> None:
        """Log sample k (a multiple of ``log_every``): state, output and held torque."""
        j = k // self.log_every
        self.z[j] = z
        self.x[j], self.xdot[j] = s.x, s.xdot
        self.ee[j] = s.ee_position
        self.tau[j] = tau

    def signals(self, samples: int) -> dict[str, NDArray[np.float64]]:
        """The named signals of :data:`~fjmanip.result.SIGNALS` for the first samples."""
        n, every = self._n, self.log_every
        k = -(-samples // every)
        xp, xd = self.x[:k], self.xdot[:k]
        y: NDArray[np.float64] = np.asarray(self._alpha * xp + xd, float)
        ref = slice(0, k * every, every)
        Z = self.z
        base = {}
        if Z.shape[1] > 4 * n:  # a free base: its pose [p, quaternion] and body twist
            base = {"base_pose": Z[:k, 4 * n : 4 * n + 7], "base_twist": Z[:k, 4 * n + 7 :]}
        return {
            **base,
            "t": self._t[ref],
            "q": Z[:k, :n],
            "dq": Z[:k, 2 * n : 3 * n],
            "qm": Z[:k, n : 2 * n],
            "dqm": Z[:k, 3 * n : 4 * n],
            "tau": self.tau[:k],
            "x": xp,
            "xdot": xd,
            "ee_position": self.ee[:k],
            "y": y,
            "y_m": self._YM[ref],
            "e_y": self._YM[ref] - y,
            "x_m": self._XM[ref],
            "u_m": self._U[ref],
        }

    def result(
        self,
        samples: int,
        controller_log: dict[str, NDArray[np.float64]],
        metadata: dict[str, Any],
        diverged_at: float | None = None,
        status: str | None = None,
    ) -> SimulationResult:
        """The result of the first ``samples`` samples.

        Its status is ``"diverged"`` when ``diverged_at`` is given, else ``status`` (by
        default ``"ok"``; ``"failed"`` when the controller failed).
        """
        status = status or ("ok" if diverged_at is None else "diverged")
        return SimulationResult(
            self.signals(samples), controller_log, metadata, status, diverged_at
        )
