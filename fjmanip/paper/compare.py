"""The paper's robustness claim, tested on off-nominal plants and scenarios.

Every controller is designed on the nominal plant of the paper's arm, then run on each
scenario.

The claim (end of Sec. V): once DSAC and DMSAC are designed under nominal conditions, "the
results are not very sensitive to uncertainties in the parameters and modeling errors,
especially when compared to fixed-gain model-free controllers or indirect adaptive control
strategies designed for the same nominal flexible-joint manipulator and validated under the
same off-nominal conditions".

Controllers (all designed on the nominal plant, :func:`design_controllers`): the paper's
DSAC and DMSAC; :class:`~fjmanip.controllers.FixedGainComposite` frozen from a nominal
DMSAC run; :class:`~fjmanip.controllers.MotorPDGravity` and
:class:`~fjmanip.controllers.ModelBasedComposite` at the ideal model's bandwidth, with
DMSAC's K_v; :class:`~fjmanip.controllers.TorqueFeedbackPBC`, joint-torque feedback
with the passivity-based motor PD at the ideal model's bandwidth (the torque-controlled
arms' standard), and :class:`~fjmanip.controllers.TorqueFeedbackImpedance`, the same with
that PD as a Cartesian impedance; :class:`~fjmanip.controllers.FeedbackLinearization`,
the reduced model's exact linearisation on the output (x, y), four error poles at the
ideal model's bandwidth; :class:`~fjmanip.controllers.DynamicFeedbackLinearization`, De
Luca's dynamic feedback with its error poles at the same bandwidth (on the nominal plant,
whose rotors do not couple to the links, no compensator is needed: it is Spong's law with
the torque taken half a control period ahead, the zero-order hold's mean); and
:class:`~fjmanip.controllers.CorrectedComposite`, the paper's DMSAC with the
integral-manifold correction. Scenarios (:data:`SCENARIOS`): the
three plants of Sec. VI, the rigid limit, a payload captured at the end effector,
stiffness degradation, torque saturation and measurement noise; and the drive made real:
backlash, Stribeck and LuGre friction and hysteresis added to the nominal joints, and two
published actuator cards (:mod:`fjmanip.motor.cards`) in place of the paper's motor layer.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.metrics import polyline_metrics
from ..controllers.base import Controller
from ..controllers.baselines import FixedGainComposite, ModelBasedComposite, MotorPDGravity
from ..controllers.dynamic_feedback import DynamicFeedbackLinearization
from ..controllers.feedback_linearization import FeedbackLinearization
from ..controllers.manifold_correction import CorrectedComposite
from ..controllers.torque_feedback import TorqueFeedbackImpedance, TorqueFeedbackPBC
from ..errors import ParameterError, SimulationDiverged
from ..io import atomic_write_text, ensure_directory, to_jsonable
from ..loop.closed_loop import build_loop
from ..loop.engine import run_loop
from ..loop.events import Event, MeasurementNoise, PayloadCapture, StiffnessChange, TorqueSaturation
from ..motor.cards import load_motor_layer
from ..motor.friction import LuGreFriction, StribeckFriction
from ..motor.hysteresis import DahlHysteresis
from ..plant.base import FlexibleJointPlant
from ..plant.rigid import rigid_limit
from ..result.result import SimulationResult
from ..versions import versions

if TYPE_CHECKING:
    from matplotlib.figure import Figure

from .preset import (
    PAPER,
    paper_controller,
    paper_dmsac_gains,
    paper_ideal_model,
    paper_initial_configuration,
    paper_output,
    paper_robot,
    paper_trajectory,
    plant_from_name,
)

__all__ = [
    "CONTROLLERS",
    "SCENARIOS",
    "Scenario",
    "compare_table",
    "design_controllers",
    "frozen_fixed_gain",
    "number_cell",
    "parse_names",
    "run_compare",
]

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Scenario:
    """A plant of the paper's arm and the events of a run.

    Attributes
    ----------
    plant : str
        ``"nominal"``, ``"soft"``, ``"nonlinear"`` or ``"rigid"`` (the nominal plant's
        rigid limit).
    events : tuple of Event
        The run's events.
    description : str
        One line for tables.
    card : str, optional
        An actuator card put on every joint in place of the plant's motor layer.
    drive : tuple of (str, object), optional
        Motor-layer fields replaced on the plant's (or the card's) layer, e.g.
        ``(("backlash", 0.002),)``.
    """

    plant: str
    events: tuple[Event, ...]
    description: str
    card: str | None = None
    drive: tuple[tuple[str, Any], ...] = ()

    def build_plant(self) -> FlexibleJointPlant:
        """The scenario's plant on the paper's arm."""
        if self.plant == "rigid":
            return rigid_limit(plant_from_name("nominal", paper_robot()))
        plant = plant_from_name(self.plant, paper_robot())
        if self.card is None and not self.drive:
            return plant
        motor = plant.motor if self.card is None else load_motor_layer(self.card, n=plant.n)
        if self.drive:
            motor = motor.replace(**dict(self.drive))
        return FlexibleJointPlant(plant.link, motor, plant.name)

    def describe(self) -> dict[str, Any]:
        """The scenario's plant, events, card and drive changes (JSON-serialisable)."""
        out: dict[str, Any] = {
            "plant": self.plant,
            "description": self.description,
            "events": [e.describe() for e in self.events],
        }
        if self.card is not None:
            out["card"] = self.card
        if self.drive:
            out["drive"] = {k: _describe_value(v) for k, v in self.drive}
        return out


def _describe_value(v: Any) -> Any:
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        fields = {f.name: getattr(v, f.name) for f in dataclasses.fields(v)}
        return {"model": type(v).__name__, **to_jsonable(fields)}
    return to_jsonable(v)


#: The drive elements the "drive made real" scenarios add to the paper's nominal joints:
#: friction levels of the order of the Appendix's (A5), a presliding stiffness σ0 that
#: the 1 ms loop resolves, a gap and a hysteresis loop of the size a harmonic drive shows.
_STRIBECK = StribeckFriction(coulomb=2.0, static=3.0, v_stribeck=0.05, viscous=0.5)
_LUGRE = LuGreFriction(2000.0, 50.0, 0.5, coulomb=2.0, static=3.0, v_stribeck=0.05)
_DAHL = DahlHysteresis([500.0, 500.0], [3.0, 3.0])


#: The scenarios, in table order. Payload: 3 kg (the two links weigh 1.5075 kg each);
#: degradation: k → 0.4 k (500 → 200 N·m/rad, the soft plant's) over 5 s from t = 20 s.
SCENARIOS: dict[str, Scenario] = {
    "nominal": Scenario("nominal", (), "the nominal plant (k = 500 N·m/rad)"),
    "rigid": Scenario("rigid", (), "the rigid limit (13)–(14) of the nominal plant"),
    "soft": Scenario("soft", (), "soft joints, k = 200 N·m/rad"),
    "nonlinear": Scenario("nonlinear", (), "the Appendix plant (A1)–(A5)"),
    "payload": Scenario(
        "nominal", (PayloadCapture(time=20.0, mass=3.0),), "a 3 kg payload captured at 20 s"
    ),
    "degradation": Scenario(
        "nominal",
        (StiffnessChange(time=20.0, factor=0.4, ramp=5.0),),
        "both joints' k ramps to 40 % over 20–25 s",
    ),
    "saturation": Scenario("nominal", (TorqueSaturation(limit=30.0),), "|τ_i| ≤ 30 N·m"),
    "noise": Scenario(
        "nominal",
        (MeasurementNoise(std_q=1e-4, std_dq=1e-3, seed=0),),
        "encoder noise 1e-4 rad, tachometer noise 1e-3 rad/s (seeded)",
    ),
    "backlash": Scenario(
        "nominal",
        (),
        "nominal joints with 2 mrad (0.11°) of backlash (exact dead zone)",
        drive=(("backlash", 0.002),),
    ),
    "stribeck": Scenario(
        "nominal",
        (),
        "nominal joints with link-side Stribeck friction (F_c 2, F_s 3 N·m, "
        "v_s 0.05 rad/s, F_v 0.5 N·m·s/rad)",
        drive=(("friction", _STRIBECK),),
    ),
    "lugre": Scenario(
        "nominal",
        (),
        "the same levels as LuGre friction (σ0 2000 N·m/rad, σ1 50, σ2 0.5 "
        "N·m·s/rad): sticking and break-away",
        drive=(("friction", _LUGRE),),
    ),
    "hysteresis": Scenario(
        "nominal",
        (),
        "nominal springs with Dahl hysteresis (σ 500 N·m/rad, T_h 3 N·m)",
        drive=(("hysteresis", _DAHL),),
    ),
    "walkman": Scenario(
        "nominal",
        (),
        "the WALK-MAN big joint card on both joints (k 9071 N·m/rad, rotor "
        "0.99 kg·m², two-sided asymmetric friction)",
        card="walkman_big",
    ),
    "manutec": Scenario(
        "nominal",
        (),
        "the Manutec r3 axis-1 card on both joints (motor-side gear spring "
        "and bearing friction reflected through N = 105)",
        card="manutec_r3_axis1",
    ),
}

#: The controllers, in table order.
CONTROLLERS: tuple[str, ...] = (
    "dsac",
    "dmsac",
    "fixed_gain",
    "motor_pd",
    "model_based",
    "torque_pbc",
    "torque_impedance",
    "feedback_linearization",
    "dmsac_manifold",
    "dynamic_feedback_linearization",
)


def design_controllers(duration: float | None = None) -> dict[str, Callable[[], Controller]]:
    """A fresh-controller factory per name, each designed on the nominal plant only.

    Parameters
    ----------
    duration : float, optional
        Length of the nominal DMSAC run the fixed gains are frozen from, s (60 s).
    """
    nominal = plant_from_name("nominal", paper_robot())
    q0 = paper_initial_configuration()
    out, ideal, dt = paper_output(), paper_ideal_model(), PAPER.control_period
    kv = float(paper_dmsac_gains().kv[0])

    @functools.cache
    def frozen() -> FixedGainComposite:  # the nominal DMSAC run, once and only if asked for
        return frozen_fixed_gain(duration, sample_time=dt)

    def fixed_gain() -> FixedGainComposite:
        f = frozen()
        return FixedGainComposite(f.K_e, f.kv, f.K_x, f.K_u, dt)

    return {
        "dsac": lambda: paper_controller("dsac"),
        "dmsac": lambda: paper_controller("dmsac"),
        "fixed_gain": fixed_gain,
        "motor_pd": lambda: MotorPDGravity.design(
            nominal, out, q0, ideal.bandwidth, sample_time=dt
        ),
        "model_based": lambda: ModelBasedComposite.design(nominal, out, ideal, kv, sample_time=dt),
        "torque_pbc": lambda: TorqueFeedbackPBC.design(
            nominal, out, q0, ideal.bandwidth, sample_time=dt
        ),
        "torque_impedance": lambda: TorqueFeedbackImpedance.design(
            nominal, out, q0, ideal.bandwidth, sample_time=dt
        ),
        "feedback_linearization": lambda: FeedbackLinearization.design(
            nominal, out, ideal, sample_time=dt
        ),
        "dmsac_manifold": lambda: CorrectedComposite(
            paper_controller("dmsac"), nominal, out, ideal
        ),
        "dynamic_feedback_linearization": lambda: DynamicFeedbackLinearization.design(
            nominal, out, ideal, sample_time=dt
        ),
    }


def frozen_fixed_gain(
    duration: float | None = None, sample_time: float | None = None
) -> FixedGainComposite:
    """The fixed-gain baseline: the gains a nominal DMSAC run of the paper settles to.

    Parameters
    ----------
    duration : float, optional
        Length of that nominal run, s (the paper's 60 s).
    sample_time : float, optional
        The baseline's control period, s.
    """
    run = run_loop(
        build_loop(
            plant_from_name("nominal", paper_robot()), paper_controller("dmsac"),
            output=paper_output(), trajectory=paper_trajectory(), ideal_model=paper_ideal_model(),
            duration=duration or PAPER.duration, q0=paper_initial_configuration(),
        )
    )  # fmt: skip
    return FixedGainComposite.frozen_from(run, sample_time=sample_time)


def parse_names(given: Sequence[str] | None, known: Sequence[str], what: str) -> list[str]:
    """The names asked for (all when none), checked against the known ones.

    Parameters
    ----------
    given : sequence of str, optional
        The names.
    known : sequence of str
        The valid names.
    what : str
        What they name, for the error.
    """
    names = list(given or known)
    bad = [g for g in names if g not in known]
    if bad:
        raise ParameterError(what, bad, f"among {', '.join(known)}")
    return names


#: The nudge, rad, on every link and motor angle of the start by which each run is rerun to
#: check that its printed figures do not depend on rounding (which is ~1e-16 of them).
NUDGE = 1e-10


def _run(
    scenario: Scenario, controller: Controller, duration: float, nudge: float = 0.0
) -> SimulationResult:
    loop = build_loop(
        scenario.build_plant(), controller, output=paper_output(), trajectory=paper_trajectory(),
        ideal_model=paper_ideal_model(), duration=duration,
        q0=paper_initial_configuration() + nudge, events=scenario.events,
    )  # fmt: skip
    try:
        return run_loop(loop)
    except SimulationDiverged as exc:
        return exc.result


def _row(scenario: str, controller: str, r: SimulationResult, wall: float) -> dict[str, Any]:
    m = polyline_metrics(r, paper_trajectory())
    return {
        "scenario": scenario,
        "controller": controller,
        "status": r.status,
        "diverged_at_s": r.diverged_at,
        "overshoot_m": m["overshoot_m"],
        "rms_error_m": m["rms_error_m"],
        "max_error_m": m["max_error_m"],
        "peak_torque_Nm": m["peak_torque_Nm"],
        "peak_torque_after_1s_Nm": m["peak_torque_after_1s_Nm"],
        "settled": bool(m["settled"]),
        "wall_time_s": wall,
    }


def _figure(scenario: str, runs: dict[str, SimulationResult]) -> Figure:
    from matplotlib.figure import Figure  # matplotlib: only when drawing

    fig = Figure(figsize=(6.8, 6.0))
    ax = fig.subplots()
    V = paper_trajectory().vertices
    ax.plot(V[:, 0], V[:, 1], "k--", lw=1.0, label="desired path")
    for name, r in runs.items():
        end = f" (diverged at {r.diverged_at:.1f} s)" if r.status != "ok" else ""
        x = r.x[r.t < (r.diverged_at - 1.0)] if r.diverged_at is not None else r.x
        ax.plot(x[:, 0], x[:, 1], lw=1.0, label=f"{name}{end}")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"{scenario}: {SCENARIOS[scenario].description}", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig


def run_compare(
    out_dir: str | Path | None,
    scenarios: Sequence[str] | None = None,
    controllers: Sequence[str] | None = None,
    duration: float | None = None,
    figures: bool = True,
    log: Callable[[str], None] | None = None,
    animate: bool = False,
    check: bool = True,
) -> dict[str, Any]:
    """Run every controller on every scenario; write ``compare.json`` and figures.

    Each run is run twice, the second time from a start :data:`NUDGE` rad away: a run
    whose printed figures differ between the two (a chaotic stretch, then perhaps settled)
    is marked ``reproducible: false``, and the table prints it without its figures, which
    depend on the processor's rounding.

    Parameters
    ----------
    out_dir : str or pathlib.Path or None
        Output folder (``None``: write nothing).
    scenarios : sequence of str, optional
        Names of :data:`SCENARIOS`; all by default.
    controllers : sequence of str, optional
        Names of :data:`CONTROLLERS`; all by default.
    duration : float, optional
        Run length, s (60 by default; the fixed gains are frozen from a run this long).
    figures : bool, optional
        One PNG per scenario with every controller's path.
    log : callable, optional
        Where progress lines go (the module's logger, at level INFO, by default).
    animate : bool, optional
        Also write ``compare_<scenario>_<controller>.mp4`` (or ``.gif``) of every run.
    check : bool, optional
        Rerun each from the nudged start (twice the time); without it no row says whether
        its figures are reproducible, and the table prints them all.
    """
    log = _log.info if log is None else log
    names = parse_names(scenarios, list(SCENARIOS), "scenarios")
    ctrls = parse_names(controllers, CONTROLLERS, "controllers")
    out = None if out_dir is None else ensure_directory(out_dir)
    T = PAPER.duration if duration is None else float(duration)
    t_all = time.perf_counter()
    make = design_controllers(T)
    rows = []
    for sc in names:
        runs = {}
        for c in ctrls:
            t0 = time.perf_counter()
            r = _run(SCENARIOS[sc], make[c](), T)
            runs[c] = r
            rows.append(_row(sc, c, r, time.perf_counter() - t0))
            if check:  # the same figures from a start 1e-10 rad away, or not reproducible
                again = _row(sc, c, _run(SCENARIOS[sc], make[c](), T, NUDGE), 0.0)
                rows[-1]["reproducible"] = _cells(again) == _cells(rows[-1])
            status = "ok" if r.status == "ok" else f"diverged at {r.diverged_at:.2f} s"
            log(f"{sc} {c}: {status}, RMS path error {rows[-1]['rms_error_m']:.4f} m")
            if out is not None and animate:
                video = r.animate(out / f"compare_{sc}_{c}.mp4", paper_robot(),
                                  trajectory=paper_trajectory(), progress=False)  # fmt: skip
                log(f"wrote {video}")
        if out is not None and figures:
            from ..result.figures import save_figure

            save_figure(_figure(sc, runs), out / f"compare_{sc}.png")
    summary = {
        "rows": rows,
        "scenarios": {k: SCENARIOS[k].describe() for k in names},
        "duration_s": T,
        "versions": versions(),
        "wall_time_s": time.perf_counter() - t_all,
    }  # fmt: skip
    if out is not None:
        text = json.dumps(to_jsonable(summary), indent=2, allow_nan=False)
        atomic_write_text(out / "compare.json", text)
        atomic_write_text(out / "compare.md", compare_table(summary) + "\n")
    return summary


def number_cell(v: Any, nd: int) -> str:
    """A number or a list of numbers for a Markdown table; ``—`` where any is missing.

    Parameters
    ----------
    v : float, sequence of float or None
        The value(s).
    nd : int
        Decimals.
    """
    a = np.atleast_1d(np.asarray(v, dtype=float))  # None becomes NaN
    return "—" if not np.all(np.isfinite(a)) else ", ".join(f"{x:.{nd}f}" for x in a)


def compare_table(summary: dict[str, Any]) -> str:
    """The comparison as a Markdown table, one row per (scenario, controller).

    A run that neither diverged nor settled onto the square by the end (a bounded, possibly
    chaotic oscillation: :func:`fjmanip.analysis.metrics.settled`, the ``settled`` field)
    is shown as such, and a run whose figures a start :data:`NUDGE` rad away changes (the
    ``reproducible`` field) as "not reproducible", both without their errors and torques:
    their digits depend on the processor's rounding (``compare.json`` keeps them).

    Parameters
    ----------
    summary : dict
        :func:`run_compare`'s return (or ``compare.json``).
    """
    rows = [
        "| scenario | controller | status | overshoot 1, 2, 3 (m) | RMS path error (m) "
        "| peak τ (N·m) | peak τ, t > 1 s (N·m) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in summary["rows"]:
        if r["status"] == "ok" and not r.get("settled", True):
            cells = ["does not settle", "—", "—", "—", "—"]
        elif not r.get("reproducible", True):
            what = "ok" if r["status"] == "ok" else "diverged"
            cells = [f"{what}, not reproducible", "—", "—", "—", "—"]
        else:
            cells = _cells(r)
        rows.append(f"| {r['scenario']} | {r['controller']} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def _cells(r: dict[str, Any]) -> list[str]:
    """A row's printed figures: status, overshoots, RMS error, peak torques."""
    if r["status"] != "ok":
        return [f"diverged at {r['diverged_at_s']:.2f} s", "—", "—", "—", "—"]
    return [
        "ok",
        number_cell(r["overshoot_m"], 3),
        f"{r['rms_error_m']:.3f}",
        number_cell(r["peak_torque_Nm"], 1),
        number_cell(r["peak_torque_after_1s_Nm"], 1),
    ]
