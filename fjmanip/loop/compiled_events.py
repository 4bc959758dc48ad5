"""The off-nominal events on the compiled engine: the same run as the Python engine's.

Every event of :mod:`fjmanip.loop.events` runs compiled on a fixed base:

* **measurement and actuator events** are handed to the loop once (``Loop.set_events``,
  ``fjmanip/steppers/_native/events.hpp``), which applies them at each control sample as
  :class:`~fjmanip.loop.events.EventRunner` does. The noise of a
  :class:`~fjmanip.loop.events.MeasurementNoise` is drawn here, before the run, from the
  event's own seeded generator in the order the Python engine draws it (per control call
  from the event's start: 2n angles, then 2n rates), so the two engines see the same
  numbers;
* **plant events** (:class:`~fjmanip.loop.events.PayloadCapture`,
  :class:`~fjmanip.loop.events.StiffnessChange`) are applied between chunks: the engine
  advances the loop to the sample where the plant changes, asks the same
  :class:`~fjmanip.loop.events.EventRunner` for the new plant and hands the loop its
  compiled stepper (``Loop.set_plant``). A ramp changes the plant at every sample of the
  ramp, as in the Python engine (about half a millisecond of set-up each).

What stays on the Python engine, with the reason in ``metadata["engine_reason"]``: events
on a free-floating base, measurement events that change a joint-torque reading (torque
noise, torque counts, a measurement delay) on a law or observer that reads the torque
sensors, and event classes other than the built-in ones.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import c_float64 as _c
from .closed_loop import ClosedLoop
from .events import (
    ComputationDelay,
    EncoderQuantization,
    Event,
    MeasurementDelay,
    MeasurementNoise,
    PayloadCapture,
    StiffnessChange,
    TorqueSaturation,
)

__all__ = ["events_unsupported_reason", "install_events", "plant_event_samples"]

_BUILT_IN: tuple[type[Event], ...] = (
    ComputationDelay,
    EncoderQuantization,
    MeasurementDelay,
    MeasurementNoise,
    PayloadCapture,
    StiffnessChange,
    TorqueSaturation,
)


def events_unsupported_reason(loop: ClosedLoop) -> str | None:
    """Why the compiled loop cannot run ``loop``'s events (``None`` when it can).

    Parameters
    ----------
    loop : ClosedLoop
        The loop.
    """
    events = tuple(loop.events)
    if not events:
        return None
    other = sorted({type(e).__name__ for e in events if type(e) not in _BUILT_IN})
    if other:
        return f"events {other} are not built in (they run on the Python engine)"
    if loop.plant.floating:
        return "off-nominal events on a free-floating base run on the Python engine"
    if getattr(loop.controller, "measures_joint_torque", False) and any(
        _acts_on_torque(e) for e in events
    ):
        return ("measurement events on a joint-torque reading run on the Python engine "
                "(it noises, counts and delays the torque sensors)")  # fmt: skip
    for e in events:
        if isinstance(e, TorqueSaturation) and np.size(e.limit) not in (1, loop.n):
            return f"a torque limit of {np.size(e.limit)} values on {loop.n} joints"
    return None


def _acts_on_torque(e: Event) -> bool:
    """Whether ``e`` changes a joint-torque reading (EventRunner.measure_torque)."""
    return (
        (isinstance(e, MeasurementNoise) and e.std_tau > 0)
        or (isinstance(e, EncoderQuantization) and e.torque_resolution is not None)
        or isinstance(e, MeasurementDelay)
    )


def _control_times(loop: ClosedLoop) -> NDArray[np.float64]:
    """The time of each control call, s: sample k = c·hold at k·dt (the engines' t)."""
    calls = -(-loop.samples // loop.controller_hold)
    return np.asarray((np.arange(calls) * loop.controller_hold) * loop.dt, dtype=np.float64)


def _noise(
    events: list[MeasurementNoise], times: NDArray[np.float64], n: int
) -> tuple[NDArray[np.float64], list[int], list[int]]:
    """The noise rows (rows, 4n) with each event's first control call and first row."""
    blocks, starts, first_rows, row = [], [], [], 0
    calls = times.size
    for e in events:
        on = np.flatnonzero(e.time <= times + 1e-12)
        start = int(on[0]) if on.size else calls
        count = calls - start
        rng = np.random.default_rng(e.seed)
        block = np.zeros((count, 4 * n))
        if e.std_q and e.std_dq:  # per call: 2n angle draws, then 2n rate draws
            block[:] = rng.normal(0.0, 1.0, (count, 4 * n))
            block[:, : 2 * n] *= e.std_q
            block[:, 2 * n :] *= e.std_dq
        elif e.std_q:
            block[:, : 2 * n] = e.std_q * rng.normal(0.0, 1.0, (count, 2 * n))
        elif e.std_dq:
            block[:, 2 * n :] = e.std_dq * rng.normal(0.0, 1.0, (count, 2 * n))
        else:
            continue  # nothing drawn, nothing added
        blocks.append(block)
        starts.append(start)
        first_rows.append(row)
        row += count
    noise = np.concatenate(blocks) if blocks else np.zeros((0, 4 * n))
    return noise, starts, first_rows


def install_events(handle: Any, loop: ClosedLoop) -> None:
    """Hand the loop's measurement and actuator events to the compiled loop.

    Parameters
    ----------
    handle : fjmanip.steppers._core.Loop
        The compiled loop, before its first chunk.
    loop : ClosedLoop
        The loop whose events it runs (:func:`events_unsupported_reason` is ``None``).
    """
    events, n = tuple(loop.events), loop.n
    if not any(e.kind in ("measurement", "actuator") for e in events):
        return
    times = _control_times(loop)

    def of(kind: type[Event]) -> list[Any]:
        return [e for e in events if isinstance(e, kind)]

    noise, starts, rows = _noise(of(MeasurementNoise), times, n)
    quant, rdelay, tdelay, sat = (
        of(EncoderQuantization),
        of(MeasurementDelay),
        of(ComputationDelay),
        of(TorqueSaturation),
    )
    ratio = loop.plant.motor.gear_ratio
    handle.set_events(
        noise=_c(noise),
        noise_start=np.asarray(starts, dtype=np.int32),
        noise_row=np.asarray(rows, dtype=np.int32),
        quant_time=_c(np.array([e.time for e in quant], dtype=float)),
        quant_resolution=_c(np.array([e.resolution for e in quant], dtype=float)),
        gear_ratio=_c(np.ones(n) if ratio is None else np.broadcast_to(ratio, (n,))),
        reading_delay_time=_c(np.array([e.time for e in rdelay], dtype=float)),
        reading_delay=np.array([e.samples for e in rdelay], dtype=np.int32),
        torque_delay_time=_c(np.array([e.time for e in tdelay], dtype=float)),
        torque_delay=np.array([e.samples for e in tdelay], dtype=np.int32),
        saturation_time=_c(np.array([e.time for e in sat], dtype=float)),
        saturation_limit=_c(
            np.array([np.broadcast_to(e.limit, (n,)) for e in sat], dtype=float).reshape(-1, n)
        ),
    )


def plant_event_samples(loop: ClosedLoop) -> NDArray[np.intp]:
    """The samples at which a plant event may change the plant, increasing.

    A capture at the first sample at or after its time, a stiffness change at every sample
    of its step or ramp (:meth:`~fjmanip.loop.events.StiffnessChange.active`), by the
    engines' clock t = k·dt.

    Parameters
    ----------
    loop : ClosedLoop
        The loop.
    """
    t = np.arange(loop.samples) * loop.dt
    hit = np.zeros(loop.samples, dtype=bool)
    for e in loop.events:
        if isinstance(e, PayloadCapture):
            first = np.flatnonzero(e.time <= t + 1e-12)
            hit[first[:1]] = True
        elif isinstance(e, StiffnessChange):
            hit |= (e.time <= t + 1e-12) & (t < e.time + e.ramp + loop.dt - 1e-12)
    return np.flatnonzero(hit)
