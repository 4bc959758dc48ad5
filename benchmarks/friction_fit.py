"""What a friction fit costs: seconds per logged second, each model, on a 1 kHz log.

A friction-only torque-sensor log of 60 s at 1 kHz (jittered stamps, 1 % dropped
samples, a 0.5 s gap; a Stribeck joint with a sensor offset and 10 mN·m of noise; the
rates computed from a quantised angle), fitted by each model of
``fjmanip identify --friction`` side by side: the whole fit (search, error bars, the
systematic refits at half and twice the cut-off and, for the models with a regularised
sign, at half and twice v_ε) and the plain least-squares fit alone. LuGre and Dahl
integrate their bristle state along the log at every step of the search. The shared
real logs (``shared/data/real-friction``) are timed too when they are there.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fjmanip.identify.friction import (
    FRICTION_FIT_MODELS,
    Extras,
    FrictionLog,
    fit_model,
    fit_segments,
    prepare,
)
from fjmanip.identify.friction.fit import plain_fit_rms
from fjmanip.identify.friction.rates import data_v_eps

from .common import table, time_call

SECONDS = 60.0
RATE = 1000.0


def synthetic_log(seconds: float = SECONDS, rate: float = RATE, seed: int = 0) -> FrictionLog:
    """The benchmark's log (module docstring)."""
    rng = np.random.default_rng(seed)
    h = 1.0 / rate
    t = h * np.arange(round(seconds * rate))
    t += rng.uniform(-0.3 * h, 0.3 * h, t.size)
    keep = (rng.random(t.size) > 0.01) & ~((t > 0.45 * seconds) & (t < 0.45 * seconds + 0.5))
    t = np.sort(t[keep])
    q = 0.5 * np.sin(0.9 * t) + 0.12 * np.sin(2.3 * t + 0.4)
    v = 0.45 * np.cos(0.9 * t) + 0.276 * np.cos(2.3 * t + 0.4)
    e = np.exp(-((v / 0.05) ** 2))
    tau = (0.8 + 0.4 * e) * np.tanh(v / 1e-4) + 1.5 * v + 0.15 + rng.normal(0, 0.01, t.size)
    enc = 2 * np.pi / 2**18
    return FrictionLog(t, ("j1",), (enc * np.round(q / enc))[:, None], tauf=tau[:, None])


def run(repeat: int) -> dict[str, Any]:
    """Seconds per logged second of each model's fit and of its plain fit."""
    log = synthetic_log()
    cutoff = 20.0
    data = prepare(log, cutoff)
    alt = [prepare(log, c).joints["j1"] for c in (0.5 * cutoff, 2.0 * cutoff)]
    segs = data.joints["j1"]
    logged = sum(float(s.t[-1] - s.t[0]) for s in segs)
    v_eps = data_v_eps([(s.t, s.q) for s in segs], cutoff, logged=False)
    rows = []
    for name in FRICTION_FIT_MODELS:
        model = fit_model(name, v_eps)

        def whole(m: Any = model) -> Any:
            return fit_segments("j1", m, Extras(), segs, refit=alt)

        def plain(m: Any = model) -> Any:
            return plain_fit_rms(m, segs)

        wall, fit = time_call(whole, repeat)
        wall_plain, _ = time_call(plain, repeat)
        rows.append({"model": name, "dynamic": model.dynamic, "rms": fit.rms,
                     "fit_s": wall, "plain_s": wall_plain,
                     "fit_s_per_logged_s": wall["median"] / logged,
                     "plain_s_per_logged_s": wall_plain["median"] / logged})  # fmt: skip
    print(f"friction fits of a {logged:.0f} s log at {RATE:g} Hz ({sum(s.t.size for s in segs)} "
          "samples), median wall time of the repeats")  # fmt: skip
    print(table(["model", "internal state", "fit RMS N·m", "whole fit s", "s per logged s",
                 "plain fit s", "plain s per logged s"],
                [[r["model"], "yes" if r["dynamic"] else "no", r["rms"], r["fit_s"]["median"],
                  r["fit_s_per_logged_s"], r["plain_s"]["median"], r["plain_s_per_logged_s"]]
                 for r in rows]))  # fmt: skip
    return {
        "suite": "friction",
        "repeat": repeat,
        "logged_s": logged,
        "samples": int(sum(s.t.size for s in segs)),
        "rows": rows,
        "notes": "fit_segments (search, sandwich errors, systematic refits) and the plain "
        "least-squares fit of each friction model on a synthetic 60 s, 1 kHz Stribeck log "
        "with jittered stamps and a gap; seconds of wall time per second of log",
    }
