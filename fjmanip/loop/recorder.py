"""The recorder of a run: the logged arrays, filled sample by sample."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..outputs.base import OutputSample
from ..plant.base import FlexibleJointPlant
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
    plant : FlexibleJointPlant, optional
        The plant: its state's parts beyond [q, q_m, q̇, q̇_m] (a free base's pose and
        twist, the drive's internal states) are logged by name, with the torque each
        transmission carries (``joint_torque``) and, with a gear ratio, the motor side's
        angle and torque. Without it the state is [q, q_m, q̇, q̇_m].
    """

    def __init__(
        self,
        n: int,
        m: int,
        samples: int,
        log_every: int,
        alpha: float,
        reference: tuple[NDArray[np.float64], ...],
        plant: FlexibleJointPlant | None = None,
    ) -> None:
        rows = -(-samples // log_every)
        self.log_every = log_every
        self._n = n
        self._alpha = alpha
        self._t, self._U, self._XM, self._YM = reference
        size = 4 * n if plant is None else plant.state_size
        self.z = np.zeros((rows, size))  # states [q, q_m, q̇, q̇_m(, base)(, internal)]
        #: (first sample, plant) of each stretch of the run, for the drive's signals
        self._plants: list[tuple[int, FlexibleJointPlant]] = [] if plant is None else [(0, plant)]
        self.torque_measured: NDArray[np.float64] | None = None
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

    def plant_changed(self, k: int, plant: FlexibleJointPlant) -> None:
        """Record that ``plant`` is in effect from sample k on (an event changed it).

        Parameters
        ----------
        k : int
            The sample.
        plant : FlexibleJointPlant
            The new plant.
        """
        self._plants.append((k, plant))

    def measure_torque(self, k: int, sensed: NDArray[np.float64]) -> None:
        """Log the joint torque the controller was given at sample k (a sensor's reading).

        Parameters
        ----------
        k : int
            The sample (logged when a multiple of ``log_every``).
        sensed : numpy.ndarray
            The reading, shape (n,), N·m.
        """
        if k % self.log_every:
            return
        if self.torque_measured is None:
            self.torque_measured = np.full((self.z.shape[0], self._n), np.nan)
        self.torque_measured[k // self.log_every] = sensed

    def transmission_torques(self, rows: NDArray[np.intp]) -> NDArray[np.float64]:
        """The torque each transmission carries at logged ``rows``, by the plant in effect.

        Parameters
        ----------
        rows : numpy.ndarray
            Logged row indices, increasing, shape (K,).

        Returns
        -------
        numpy.ndarray
            Shape (K, n), N·m (the plant of each stretch of the run, see
            :meth:`plant_changed`).
        """
        rows = np.asarray(rows, dtype=np.intp)
        out = np.full((rows.size, self._n), np.nan)
        starts = [-(-k0 // self.log_every) for k0, _ in self._plants] + [np.iinfo(np.intp).max]
        for (_, p), r0, r1 in zip(self._plants, starts[:-1], starts[1:], strict=True):
            pick = (rows >= r0) & (rows < r1)
            if np.any(pick):
                out[pick] = p.transmission_torques(self.z[rows[pick]])
        return out

    def _drive_signals(self, k: int) -> dict[str, NDArray[np.float64]]:
        """The plant's named state parts, joint torque and motor side, first k rows."""
        if not self._plants:
            return {}
        Z, n = self.z[:k], self._n
        plant = self._plants[0][1]
        out = {name: Z[:, part] for name, part in plant.state_parts.items()
               if name not in ("q", "qm", "dq", "dqm")}  # fmt: skip
        out["joint_torque"] = self.transmission_torques(np.arange(k))
        ratio = plant.motor.gear_ratio
        if np.any(ratio != 1.0):  # what the motor side reads and is commanded in
            out["motor_angle"] = Z[:, n : 2 * n] * ratio
            out["motor_torque"] = self.tau[:k] / ratio
        if self.torque_measured is not None:
            out["joint_torque_measured"] = self.torque_measured[:k]
        return out

    def signals(self, samples: int) -> dict[str, NDArray[np.float64]]:
        """The named signals of :data:`~fjmanip.result.SIGNALS` for the first samples."""
        n, every = self._n, self.log_every
        k = -(-samples // every)
        xp, xd = self.x[:k], self.xdot[:k]
        y: NDArray[np.float64] = np.asarray(self._alpha * xp + xd, float)
        ref = slice(0, k * every, every)
        Z = self.z
        return {
            **self._drive_signals(k),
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
