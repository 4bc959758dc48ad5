"""Synthetic torque-sensor logs of known friction, written as a real arm's logger would.

The stamps jitter (uniform ±0.3 of a period), a few samples go missing, and one gap of
half a second splits the log; the friction torque carries a constant sensor offset, a
cogging ripple periodic in q, and white sensor noise; the angle is quantised by the
link encoder (:data:`ENCODER`). The rates are not logged: the
command differentiates q itself, as it must for most real logs.
"""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

#: The known friction (a Stribeck curve) and the extra terms.
STRIBECK = {"coulomb": 0.8, "static": 1.2, "v_stribeck": 0.05, "viscous": 1.5, "delta": 2.0}
OFFSET = 0.15  # N·m, the sensor's
COGGING = 0.06  # N·m, amplitude of the first harmonic in q
COGGING_PERIOD = 0.5  # rad
NOISE = 0.01  # N·m
#: The link encoder: 2^18 counts a turn (what a torque-controlled arm's link side carries).
ENCODER = 2 * np.pi / 2**18
#: A LuGre joint (presliding and stick-slip need it).
LUGRE = {"sigma0": 2000.0, "coulomb": 0.6, "static": 0.9, "v_stribeck": 0.03, "sigma2": 0.8}


def stamps(rate: float, seconds: float, rng: np.random.Generator) -> np.ndarray:
    """Jittered stamps at ``rate`` Hz with 1 % of the samples dropped and one 0.5 s gap."""
    h = 1.0 / rate
    t = np.arange(0.0, seconds, h) + rng.uniform(-0.3 * h, 0.3 * h, int(np.ceil(seconds * rate)))
    keep = rng.random(t.size) > 0.01
    keep &= ~((t > 0.45 * seconds) & (t < 0.45 * seconds + 0.5))
    return np.sort(t[keep])


def motion(t: np.ndarray, speed: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A back-and-forth trajectory through zero speed: q (rad) and q̇ (rad/s)."""
    w1, w2 = 0.9 * speed, 2.3 * speed
    q = 0.5 * np.sin(w1 * t) + 0.12 * np.sin(w2 * t + 0.4)
    v = 0.5 * w1 * np.cos(w1 * t) + 0.12 * w2 * np.cos(w2 * t + 0.4)
    return q, v


def quantised(q: np.ndarray) -> np.ndarray:
    """The angle as the link encoder reads it, rad."""
    return ENCODER * np.round(q / ENCODER)


def stribeck_torque(v: np.ndarray, p: dict = STRIBECK, v_eps: float = 1e-4) -> np.ndarray:
    """Stribeck friction torque, N·m (the sign regularised over 1e-4 rad/s: near a step)."""
    e = np.exp(-(np.abs(v / p["v_stribeck"]) ** p["delta"]))
    return (p["coulomb"] + (p["static"] - p["coulomb"]) * e) * np.tanh(v / v_eps) + p["viscous"] * v


def lugre_torque(t: np.ndarray, speed: float = 1.0, p: dict = LUGRE) -> np.ndarray:
    """LuGre friction (σ1 = 0) along :func:`motion`, integrated finely by solve_ivp."""

    def g(v):
        return p["coulomb"] + (p["static"] - p["coulomb"]) * np.exp(-((v / p["v_stribeck"]) ** 2))

    def rhs(s, w):
        v = motion(np.array([s]), speed)[1][0]
        return [p["sigma0"] * v - p["sigma0"] * abs(v) * w[0] / g(v)]

    sol = solve_ivp(rhs, (t[0], t[-1]), [0.0], t_eval=t, rtol=1e-9, atol=1e-10, max_step=2e-3)
    v = motion(t, speed)[1]
    return sol.y[0] + p["sigma2"] * v


def write_log(path: Path, t: np.ndarray, columns: dict[str, np.ndarray]) -> Path:
    """Write ``t`` and the columns as a (gzipped, for ``.gz``) CSV."""
    header = ",".join(["t", *columns])
    body = np.column_stack([t, *columns.values()])
    rows = [header, *(",".join(f"{x:.9g}" for x in row) for row in body)]
    text = "\n".join(rows) + "\n"
    if path.suffix == ".gz":
        with gzip.open(path, "wt") as fh:
            fh.write(text)
    else:
        path.write_text(text)
    return path


def stribeck_log(path: Path, seed: int, seconds: float = 30.0, speed: float = 1.0) -> Path:
    """A friction-only log of the Stribeck joint with offset, cogging and noise."""
    rng = np.random.default_rng(seed)
    t = stamps(1000.0, seconds, rng)
    q, v = motion(t, speed)
    tau = (
        stribeck_torque(v)
        + OFFSET
        + COGGING * np.cos(2 * np.pi * q / COGGING_PERIOD)
        + rng.normal(0.0, NOISE, t.size)
    )
    return write_log(path, t, {"q_j1": quantised(q), "tauf_j1": tau})
