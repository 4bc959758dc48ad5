"""Rates of a jittered log, per segment, and what the rate signal's noise says about v_ε.

A real log's stamps jitter, so the drive-identification filter
(:func:`fjmanip.identify.signals.low_pass`, which needs even samples) runs on a uniform
grid: within each gap-free segment, q is interpolated linearly onto a grid at the
segment's median period, low-passed forward and backward (second-order Butterworth at
``cutoff`` Hz, no phase lag), differentiated by central differences, and the rate and
acceleration read back at the logged stamps. No value is carried across a gap. A
zero-phase filter is wrong at a record's ends (its padding guesses what lies beyond), and
its second derivative most of all: :func:`edge_samples` is the stretch of
:data:`EDGE_CUTOFF_PERIODS` / cutoff seconds dropped at each end of each segment whose
rates were computed (a 16 s log at 20 Hz loses 0.2 s per segment; the acceleration's
error there falls from a twentieth of its range to a thousandth of it).

The regularised sign tanh(v / v_ε) of the friction models should not switch on the rate's
noise, so :func:`data_v_eps` takes v_ε as a few times its spread. A logged rate's noise is
measured directly (:func:`rate_noise`: the rate minus its own low-passed version, never
below one encoder count per period); a computed rate's is the angle's noise
(:func:`position_noise`, never below the encoder's quantisation) times the derivative
filter's gain (:func:`rate_gain`), since the filtered rate itself shows no noise above
its own cut-off.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ...errors import ParameterError
from ..signals import low_pass
from .log import FrictionLog, Segment

__all__ = ["EDGE_CUTOFF_PERIODS", "NOISE_SIGMAS", "data_v_eps", "edge_samples", "position_noise",
           "rate_gain", "rate_noise", "segment_rates"]  # fmt: skip

#: Computed rates are dropped within this many cut-off periods (1 / cutoff) of a segment's end.
EDGE_CUTOFF_PERIODS = 2.0

#: v_ε from the data: this many standard deviations of the rate signal's noise.
NOISE_SIGMAS = 3.0


def _uniform(t: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
    period = float(np.median(np.diff(t)))
    count = max(int(np.floor((t[-1] - t[0]) / period)) + 1, 2)
    return t[0] + period * np.arange(count), period


def edge_samples(t: NDArray[np.float64], cutoff: float) -> NDArray[np.bool_]:
    """The samples of a segment far enough from its ends for filtered rates (module docstring).

    Parameters
    ----------
    t : numpy.ndarray
        The segment's stamps, (K,), s.
    cutoff : float
        The filter's cut-off, Hz.

    Returns
    -------
    numpy.ndarray
        (K,) booleans: True where the sample is kept.
    """
    edge = EDGE_CUTOFF_PERIODS / cutoff
    return np.asarray((t >= t[0] + edge) & (t <= t[-1] - edge), bool)


def segment_rates(
    log: FrictionLog, segment: Segment, cutoff: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Rate and acceleration of q at the segment's stamps (module docstring).

    Parameters
    ----------
    log : FrictionLog
        The log.
    segment : Segment
        One of ``log.segments()``.
    cutoff : float
        The low-pass cut-off, Hz (below half the segment's median sample rate).

    Returns
    -------
    dq, ddq : numpy.ndarray
        (K_s, n) each, rad/s and rad/s².
    """
    t = log.t[segment.slice]
    q = log.q[segment.slice]
    grid, period = _uniform(t)
    nyquist = 0.5 / period
    if not (np.isfinite(cutoff) and 0.0 < cutoff < nyquist):
        raise ParameterError(
            "cutoff", cutoff, f"finite, > 0 and below the log's Nyquist {nyquist:.4g} Hz (--cutoff)"
        )
    qg = np.column_stack([np.interp(grid, t, q[:, j]) for j in range(q.shape[1])])
    if grid.size < 16:  # too short to filter: plain differences
        dqg = np.gradient(qg, period, axis=0)
    else:
        dqg = np.gradient(low_pass(qg, period, cutoff), period, axis=0)
    ddqg = np.gradient(dqg, period, axis=0) if grid.size > 2 else np.zeros_like(dqg)
    dq = np.column_stack([np.interp(t, grid, dqg[:, j]) for j in range(q.shape[1])])
    ddq = np.column_stack([np.interp(t, grid, ddqg[:, j]) for j in range(q.shape[1])])
    return dq, ddq


def rate_noise(t: NDArray[np.float64], v: NDArray[np.float64], cutoff: float) -> float:
    """The noise spread of a rate signal, rad/s: v minus its low-passed self, robustly.

    Parameters
    ----------
    t : numpy.ndarray
        Stamps of one segment, (K,), s.
    v : numpy.ndarray
        The rate at those stamps, (K,), rad/s.
    cutoff : float
        The low-pass cut-off, Hz: what lies above it counts as noise.
    """
    grid, period = _uniform(t)
    if grid.size < 32:
        return 0.0
    cut = min(cutoff, 0.2 / period)
    vg = np.interp(grid, t, v)
    rest = vg - low_pass(vg, period, cut)
    mad = float(np.median(np.abs(rest - np.median(rest))))
    return 1.4826 * mad  # the MAD's Gaussian-consistent spread: robust to a few spikes


def position_noise(t: NDArray[np.float64], q: NDArray[np.float64], cutoff: float) -> float:
    """The noise spread of an angle signal, rad: q minus its low-passed self, robustly.

    Parameters
    ----------
    t : numpy.ndarray
        Stamps of one segment, (K,), s.
    q : numpy.ndarray
        The angle at those stamps, (K,), rad.
    cutoff : float
        The low-pass cut-off, Hz.
    """
    return rate_noise(t, q, cutoff)


def rate_gain(period: float, cutoff: float) -> float:
    """The computed rate's noise per unit of white angle noise, 1/s.

    The root-sum-square of the impulse response of what :func:`segment_rates` does to q
    (the zero-phase low-pass, then central differences): white angle noise of spread σ_q
    gives a rate noise of σ_q times this.

    Parameters
    ----------
    period : float
        The grid's sample period, s.
    cutoff : float
        The low-pass cut-off, Hz.
    """
    k = max(256, int(16.0 / (cutoff * period)))
    x = np.zeros(k)
    x[k // 2] = 1.0
    y = np.gradient(low_pass(x, period, cutoff), period)
    return float(np.sqrt(np.sum(y * y)))


def data_v_eps(
    segments: Sequence[tuple[NDArray[np.float64], NDArray[np.float64]]],
    cutoff: float,
    encoder_resolution: float = 0.0,
    *,
    logged: bool = True,
) -> float:
    """The friction sign's regularisation velocity of one joint, from the data, rad/s.

    ``NOISE_SIGMAS`` times the rate's noise: measured on the logged rate
    (:func:`rate_noise`; at least one encoder count per median period, the resolution of
    the drive's own differences), or, for rates computed from q, the angle's noise
    (:func:`position_noise`, at least the encoder's quantisation, resolution / √12)
    carried through the derivative filter (:func:`rate_gain`). The median over segments;
    never below 1e-6 rad/s.

    Parameters
    ----------
    segments : sequence of (t, x)
        Each segment's stamps (K,) s and the joint's logged rate (K,) rad/s, or, with
        ``logged=False``, its angle (K,) rad.
    cutoff : float
        The low-pass cut-off, Hz.
    encoder_resolution : float, optional
        One encoder count, rad (0: unknown).
    logged : bool, optional
        Whether ``x`` is a logged rate (True) or the angle the rate is computed from.
    """
    period = float(np.median(np.concatenate([np.diff(t) for t, _ in segments])))
    if logged:
        noise = float(np.median([rate_noise(t, v, cutoff) for t, v in segments]))
        floor = encoder_resolution / period if encoder_resolution > 0 else 0.0
        return max(NOISE_SIGMAS * noise, floor, 1e-6)
    sigma_q = float(np.median([position_noise(t, q, cutoff) for t, q in segments]))
    sigma_q = max(sigma_q, encoder_resolution / np.sqrt(12.0))
    return max(NOISE_SIGMAS * sigma_q * rate_gain(period, cutoff), 1e-6)
