"""What ``fjmanip excite`` and ``fjmanip identify`` do, apart from parsing their options.

``excite ROBOT --out FILE.csv``: design a Fourier excitation for the arm (on its
``--motor`` drive, or a representative one) and write it as a joint trajectory CSV, with
its design (condition numbers, peaks against the limits) beside it as JSON.
``identify LOG... --robot ROBOT --model ELEMENTS --out DIR``: fit the drive, and write
``DIR/report.json`` (estimates, standard errors, residuals, what could not be identified
and why), and when every parameter was identified ``DIR/card.toml`` (an actuator card
for ``--motor``) and ``DIR/identify.png``; ``--validate LOG`` replays a held-out log on the
fitted drive and adds the prediction error to the report.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..io import atomic_write_text, ensure_directory, to_jsonable
from ..motor.cards import load_motor_layer
from ..plant.representative import representative_motor_layer
from ..robot.loading import load_robot
from .excitation import design_excitation, write_excitation
from .fit import identify
from .log import read_drive_logs
from .validate import validate, write_card

__all__ = ["drive_v_eps", "run_excite", "run_identify"]

_log = logging.getLogger(__name__)

#: The most waypoints ``fjmanip excite`` writes (10 ms apart: 10⁷ is 28 hours).
MAX_EXCITATION_ROWS = 1e7


def run_excite(
    robot: str,
    out: str | Path,
    *,
    motor: str | None = None,
    period: float = 10.0,
    harmonics: int = 5,
    amplitude: float = 0.8,
    rate_limit: float = 2.0,
    torque_limit: float | None = None,
    cycles: int = 2,
    seed: int = 0,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Design and write an excitation (module docstring); returns its design.

    Parameters
    ----------
    robot : str
        A URDF path or a robot name.
    out : str or pathlib.Path
        The CSV to write (its design goes to the same name with ``.json``).
    motor : str, optional
        The prior drive: a motor-layer file or cards; representative by default.
    period, harmonics, amplitude, rate_limit, torque_limit
        :func:`~fjmanip.identify.design_excitation`'s.
    cycles : int, optional
        Periods written.
    seed : int, optional
        The optimiser's starts.
    log : callable, optional
        Where progress lines go (the module's logger, at level INFO, by default).
    """
    if isinstance(cycles, bool) or int(cycles) != cycles or cycles < 1:
        raise ParameterError("--cycles", cycles, "a whole number of periods, 1 or more")
    if not (np.isfinite(period) and period > 0):
        raise ParameterError("--period", period, "finite and > 0, s")
    rows = cycles * period / 0.01
    if rows > MAX_EXCITATION_ROWS:
        most = int(MAX_EXCITATION_ROWS * 0.01 / period)
        raise ParameterError("--cycles", cycles, f"at most {most} periods of {period:g} s: "
                             f"{rows:.3g} waypoints at 10 ms would exceed "
                             f"{MAX_EXCITATION_ROWS:.0e}")  # fmt: skip
    import os

    folder = Path(out).resolve().parent
    if not (folder.is_dir() and os.access(folder, os.W_OK)):  # before the design, not after
        raise ParameterError("--out", str(out), f"a file in an existing, writable folder "
                             f"({folder} is not)")  # fmt: skip
    log = _log.info if log is None else log
    link = load_robot(robot)
    prior = load_motor_layer(motor, n=link.n) if motor else representative_motor_layer(link)
    log(f"designing a {harmonics}-harmonic excitation of {period:g} s for {link.name} ...")
    traj, info = design_excitation(link, prior, period=period, harmonics=harmonics,
                                   amplitude=amplitude, rate_limit=rate_limit,
                                   torque_limit=torque_limit, seed=seed)  # fmt: skip
    path = write_excitation(traj, out, cycles=cycles)
    info = {**info, "robot": link.name, "joints": link.joint_names, "prior_motor": motor
            or "representative", "file": str(path), "cycles": cycles}  # fmt: skip
    atomic_write_text(path.with_suffix(".json"), json.dumps(to_jsonable(info), indent=2))
    return info


def run_identify(
    logs: Sequence[str],
    robot: str,
    out: str | Path,
    *,
    model: Sequence[str] = ("damping", "friction", "motor_friction"),
    validate_log: str | None = None,
    cutoff: float = 20.0,
    v_eps: float | None = None,
    encoder_resolution: float = 0.0,
    gear_ratio: float = 1.0,
    name: str = "identified",
    horizon: float = 1.0,
    figures: bool = True,
    motor_side: bool = False,
    gravity: bool = False,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Identify, report, and (when identified) write the card and the figures.

    Parameters
    ----------
    logs : sequence of str
        The logs fitted to.
    robot : str
        A URDF path or a robot name (the link dynamics).
    out : str or pathlib.Path
        The output folder.
    model : sequence of str, optional
        The elements fitted besides rotor inertia and stiffness (:data:`ELEMENTS`).
    validate_log : str, optional
        A held-out log.
    cutoff : float, optional
        :func:`~fjmanip.identify.identify`'s.
    v_eps : float, optional
        The friction's sign regularisation, rad/s; by default from the data
        (:func:`drive_v_eps`).
    encoder_resolution : float, optional
        One encoder count, rad (link side; the motor's behind the gear), the least
        quantisation :func:`drive_v_eps` assumes (0: read from the data alone).
    gear_ratio : float, optional
        N, for the card's motor-side readings.
    name : str, optional
        The card's name.
    horizon : float, optional
        The validation's open-loop window, s.
    figures : bool, optional
        Write ``identify.png``.
    motor_side : bool, optional
        The logs' qm and tau columns are the motor's own (motor radians, motor torque):
        turned link-side with ``gear_ratio`` first.
    gravity : bool, optional
        The logs were taken under standard gravity (``--gravity``). Without it, a log that
        records its gravity (an fjmanip result) is fitted with that gravity, and logs that
        disagree are refused.
    log : callable, optional
        Where progress lines go (the module's logger, at level INFO, by default).

    Returns
    -------
    dict
        The report (``report.json``), with ``files`` and, with a held-out log,
        ``validation``.
    """
    log = _log.info if log is None else log

    def read(path: str) -> list[Any]:  # a real logger's stamps: split at gaps, resampled
        return [lg.to_link_side(gear_ratio) if motor_side else lg for lg in read_drive_logs(path)]

    data = [piece for p in logs for piece in read(p)]
    # the held-out log read now, before the fit: a bad file is refused before any work
    held_pieces = read(validate_log) if validate_log is not None else []
    recorded = {tuple(float(x) for x in lg.gravity) for lg in data if lg.gravity is not None}
    if len(recorded) > 1:
        raise ParameterError("logs", sorted(recorded), "logs taken under one gravity (their "
                             "results' metadata differ): identify them apart")  # fmt: skip
    if gravity:
        link = load_robot(robot, gravity=True)
        where = "--gravity"
    elif recorded and any(recorded.copy().pop()):
        vector = recorded.pop()
        link = load_robot(robot, gravity=vector)
        where = "the logs' own metadata"
    else:
        link = load_robot(robot)
        where = "off"
    log(f"identifying {', '.join(('rotor_inertia', 'stiffness', *model))} of {link.name} "
        f"from {len(data)} log(s) ...")  # fmt: skip
    source = "--v-eps"
    if v_eps is not None and not (np.isfinite(v_eps) and v_eps > 0):
        raise ParameterError("--v-eps", v_eps, "finite and > 0, rad/s, or left out (from the data)")
    if not (np.isfinite(encoder_resolution) and encoder_resolution >= 0):
        raise ParameterError("--encoder-resolution", encoder_resolution, "finite and >= 0, rad")
    if v_eps is None:
        v_eps, source = drive_v_eps(data, cutoff, encoder_resolution), "the data"
    fit = identify(data, link, tuple(model), cutoff=cutoff, v_eps=v_eps)
    directory = ensure_directory(out)
    report = fit.report()
    report["gravity_source"] = where
    report["friction_v_eps_source"] = source
    card, png = directory / "card.toml", directory / "identify.png"
    if fit.identified and validate_log is not None:
        held = max(held_pieces, key=lambda lg: lg.t.size)  # its longest piece
        report["validation"] = validate(fit, held, link, horizon=horizon)
    files = [str(directory / "report.json")]
    if fit.identified:
        files += [str(card), *([str(png)] if figures else [])]
    report["files"] = files
    # the report first: a card never stands without the report that explains it
    atomic_write_text(directory / "report.json", json.dumps(to_jsonable(report), indent=2))
    if fit.identified:
        write_card(fit, card, name, gear_ratio)
        if figures:
            from ..result.figures import save_figure
            from .figures import identification_figure

            save_figure(identification_figure(fit, data, link), png)
    return report


def drive_v_eps(logs: Sequence[Any], cutoff: float, encoder_resolution: float = 0.0) -> float:
    """The friction's sign regularisation from drive logs, rad/s.

    Three standard deviations of the filtered rate's noise
    (:func:`fjmanip.identify.friction.rates.data_v_eps` on the angles), the largest over
    the logs, the joints and the two sides (link angle, and motor angle link-side): the
    sign should not switch on noise, on either side. Never below 1e-6 rad/s.

    Parameters
    ----------
    logs : sequence of DriveLog
        The logs, link-side.
    cutoff : float
        The derivative filter's cut-off, Hz.
    encoder_resolution : float, optional
        One encoder count, rad (0: unknown).
    """
    from .friction.rates import data_v_eps

    out = 1e-6
    for lg in logs:
        for x in (lg.q, lg.qm):
            for j in range(x.shape[1]):
                out = max(out, data_v_eps([(lg.t, x[:, j])], cutoff, encoder_resolution,
                                          logged=False))  # fmt: skip
    return out
