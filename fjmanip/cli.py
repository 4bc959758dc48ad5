"""The ``fjmanip`` command and its subcommands.

``paper``, ``simulate``, ``compare``, ``campaign``, ``robots``, ``cards``, ``excite`` and
``identify``.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .arm_laws import ARM_LAWS
from .errors import FjmanipError, ParameterError

__all__ = ["build_parser", "main"]

_log = logging.getLogger("fjmanip.cli")

_DESCRIPTION = (
    "Simulation and adaptive output-feedback control of flexible-joint manipulators. "
    "'fjmanip paper' runs the paper's six benchmark cases and compares them with its "
    "figures; 'fjmanip simulate ROBOT' runs one closed loop; 'fjmanip compare' tests the "
    "paper's robustness claim against baseline controllers; 'fjmanip campaign' runs "
    "parameter sweeps and Monte-Carlo studies; 'fjmanip robots' lists the "
    "robots known by name."
)


def _cmd_paper(args: argparse.Namespace) -> int:
    from .paper.benchmark import parse_cases, run_paper

    cases = parse_cases(args.cases)
    summary = run_paper(
        args.out,
        cases,
        substeps=args.substeps,
        figures=not args.no_figures,
        duration=args.duration,
        table=print,
        variant=args.gains,
        backend=args.backend,
        animate=args.animate,
    )
    print(
        f"wrote {args.out}/summary.json ({len(summary['cases'])} cases, "
        f"{summary['wall_time_s']:.1f} s)"
    )
    return 0


def _paper_defaults(args: argparse.Namespace) -> bool:
    """The paper's own case: its arm, no output or trajectory or motor chosen."""
    from .paper.preset import PAPER

    chosen = (args.output, args.trajectory, args.motor, args.lock, args.keep, args.chain,
              args.end_effector)  # fmt: skip
    paper_law = args.controller in ("dsac", "dmsac")  # the paper's gains exist for these
    return args.robot == PAPER.robot and paper_law and not any(chosen) and not args.gravity


def _run_paper_arm(args: argparse.Namespace) -> tuple[Any, float | None, dict[str, Any]]:
    """The paper's arm with the paper's plant, gains, square and 60 s (its preset)."""
    from .api import simulate
    from .controllers import DMSAC, DSAC
    from .errors import SimulationDiverged
    from .paper.preset import paper_dmsac_gains, paper_dsac_gains

    if args.alpha is not None:
        from .errors import ParameterError
        from .paper.preset import paper_output

        raise ParameterError(
            "--alpha", args.alpha,
            f"left out here: the paper's case keeps its alpha = {paper_output().alpha:g} 1/s "
            "with its gains; give --output or --trajectory to design gains for another alpha",
        )  # fmt: skip
    ctrl = DSAC(paper_dsac_gains()) if args.controller == "dsac" else DMSAC(paper_dmsac_gains())
    try:
        res, diverged = simulate(
            args.robot, ctrl, plant=args.plant, duration=args.duration, dt=args.dt,
            substeps=args.substeps, backend=args.backend, progress=_progress(args),
            base=args.base, sensors=_sensors(args),
        ), None  # fmt: skip
    except SimulationDiverged as exc:
        res, diverged = exc.result, float(exc.time)
    return res, diverged, {"robot": args.robot, "gains": "the paper's (Sec. VI)", **res.summary()}


def _run_designed(args: argparse.Namespace, say: Any) -> tuple[Any, float | None, dict[str, Any]]:
    """Any other arm or choice: the arm's plant, a demo path and designed, verified gains."""
    from .api import simulate
    from .arm_run import parse_output
    from .errors import ParameterError, SimulationDiverged
    from .robot.loading import load_robot

    if args.plant is not None:
        raise ParameterError(
            "--plant", args.plant,
            "left out here: it picks one of the paper's plants on the paper's arm with no "
            "other choice; give this arm's motor data with --motor FILE.toml",
        )  # fmt: skip
    link = load_robot(
        args.robot, end_effector=args.end_effector, actuated_joints=args.keep or None,
        lock=args.lock, chain=args.chain, gravity=args.gravity,
    )  # fmt: skip
    try:
        res, diverged = simulate(
            link, args.controller,
            output=parse_output(args.output or "joint", 1.0 if args.alpha is None else args.alpha),
            trajectory=args.trajectory, duration=args.duration, dt=args.dt, base=args.base,
            motor=args.motor, log=say, progress=_progress(args), substeps=args.substeps,
            backend=args.backend, sensors=_sensors(args),
        ), None  # fmt: skip
    except SimulationDiverged as exc:
        res, diverged = exc.result, float(exc.time)
    return res, diverged, res.summary()


def _sensors(args: argparse.Namespace) -> Any:
    """``--sensors`` and ``--observer-start``: the suite and its observer's first prediction.

    Without ``--sensors``, the whole state (``"link"``).
    """
    import dataclasses

    from .errors import ParameterError
    from .observers.suite import Sensors

    start = getattr(args, "observer_start", None)
    if args.sensors is None:
        if start is not None:
            raise ParameterError(
                "--observer-start", start,
                "a --sensors suite with a state observer (e.g. --sensors motor-encoders): "
                "without --sensors the controller reads the whole state",
            )  # fmt: skip
        return "link"
    suite = Sensors.parse(args.sensors, option="--sensors")
    if start is None:
        return suite
    try:
        z = [float(v) for v in start.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(
            "--observer-start", start, "comma-separated numbers [q, θ, q̇, θ̇] (4n of them)"
        ) from None
    return dataclasses.replace(suite, initial=z)  # a bad z: _cmd_simulate names the option


def _progress(args: argparse.Namespace) -> Any:
    """The simulated time as a progress bar (none with ``-q``)."""
    from .progress import ProgressBar

    return None if args.quiet else ProgressBar("simulating", "s")


def _cmd_simulate(args: argparse.Namespace) -> int:
    import time

    from .io import ensure_directory, folder_lock

    start = time.perf_counter()
    out = ensure_directory(Path(args.out))  # before simulating
    # one run a folder at a time: a second on it is refused at once, with the first's pid
    with folder_lock(out, ".simulate.lock", "simulation"):
        return _simulate_into(args, out, start)


def _simulate_into(args: argparse.Namespace, out: Path, start: float) -> int:
    import time
    from concurrent.futures import ThreadPoolExecutor

    from .arm_run import EXIT_CODES
    from .errors import ParameterError
    from .io import atomic_write_text, to_jsonable
    from .result.figures import save_case_figures

    say = _log.info
    try:
        if _paper_defaults(args):
            res, diverged, summary = _run_paper_arm(args)
        else:
            res, diverged, summary = _run_designed(args, say)
    except ParameterError as exc:  # the observer's start checked (Sensors, wrap): the option
        if exc.name != "sensors.initial" or getattr(args, "observer_start", None) is None:
            raise
        raise ParameterError("--observer-start", args.observer_start, exc.requirement) from exc
    # the result is written while the figures are drawn
    with ThreadPoolExecutor(max_workers=1) as pool:
        saving = pool.submit(res.save, out / "result.npz")
        figures = [] if args.no_figures else save_case_figures(res, None, out, "run", args.robot)
        path = saving.result()
    summary["files"] = [str(path)] + [str(f) for f in figures]
    summary["end_to_end_s"] = time.perf_counter() - start
    atomic_write_text(out / "summary.json", json.dumps(to_jsonable(summary), indent=2))
    status = summary["status"]
    if diverged is not None:
        print(f"fjmanip: simulation diverged at t = {diverged:.4f} s; partial result -> {path}",
              file=sys.stderr)  # fmt: skip
    else:
        print(f"{args.robot} {args.controller}: {status}; {_summary_line(summary)} "
              f"-> {out}/summary.json")  # fmt: skip
    if status == "unverified":
        for reason in summary["checks"]["flags"]:
            print(f"fjmanip: unverified: {reason}", file=sys.stderr)
    if args.animate:
        print("wrote", res.animate(out / "result.mp4"))
    if args.replay:
        print("wrote", res.replay(out / "result.html"))
    return EXIT_CODES.get(status, 1)


def _summary_line(summary: dict[str, Any]) -> str:
    """Peak efforts, the worst error and the timing of a run, each in its units."""
    peaks = summary.get("peak_effort", {})
    units = summary.get("effort_units", {})
    line = "peak effort " + ", ".join(f"{j} {v:.3g} {units.get(j, '')}" for j, v in peaks.items())
    shares = summary.get("rms_error_share_of_travel") or {}
    finite = {k: v for k, v in shares.items() if v == v}
    if finite:
        worst = max(finite, key=lambda k: finite[k])
        err = summary["rms_error_after_transient"][worst]
        line += (f"; worst RMS error {worst} {err:.3g} {summary['units'][worst]} "
                 f"({100 * finite[worst]:.2f} % of travel)")  # fmt: skip
    base = summary.get("base", {})
    if "attitude_peak_deg" in base:
        line += f"; base turned up to {base['attitude_peak_deg']:.3g} deg"
    run_s = summary.get("wall_time_s")
    if run_s is not None:
        line += f"; run {run_s:.2f} s of {summary['end_to_end_s']:.2f} s end to end"
    return line


def _cmd_animate(args: argparse.Namespace) -> int:
    from .result import SimulationResult
    from .result.animation import link_from_metadata, save_frame

    res = SimulationResult.load(args.result)
    out = Path(args.output)
    if out.suffix == ".png":
        path = save_frame(res, link_from_metadata(res), out, args.at)
    elif out.suffix == ".html":
        path = res.replay(out, speed=args.speed)
    else:
        path = res.animate(out, speed=args.speed, fps=args.fps)
    print("wrote", path)
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from .paper.compare import compare_table, run_compare

    summary = run_compare(
        args.out,
        args.scenarios,
        args.controllers,
        duration=args.duration,
        figures=not args.no_figures,
        animate=args.animate,
        check=not args.no_check,
    )
    print(compare_table(summary))
    print(f"wrote {args.out}/compare.json, compare.md ({summary['wall_time_s']:.1f} s)")
    return 0


def _cmd_campaign(args: argparse.Namespace) -> int:
    from .campaign import STUDIES, run_study

    if args.action and args.action[0] not in ("status", "export", "plot"):
        return _arm_campaign(args)
    if args.action:
        return _campaign_action(args)
    if args.controller or args.vary:
        from .errors import ParameterError

        raise ParameterError(
            "--controller/--vary", args.controller or args.vary,
            "an arm study's: give the ROBOT (fjmanip campaign ur5 --vary ...)",
        )  # fmt: skip
    names = list(STUDIES) if args.study in (None, "paper") else [args.study]
    for name in names:
        folder = Path(args.out or "campaign_results") / name
        result, table = run_study(
            name,
            folder,
            duration=args.duration,
            samples=args.samples,
            seed=args.seed,
            executor=args.executor,
            workers=args.workers,
            scheduler=args.scheduler,
            keep_results=args.keep_results,
        )
        print(table)
        print(
            f"{name}: {result.computed} runs computed, {result.skipped} already done, "
            f"{result.wall_time_s:.1f} s -> {folder}/table.csv"
        )
    return 0


#: Failed or diverged runs ``fjmanip campaign status`` lists, at most.
_STATUS_LISTED = 20


def _arm_campaign(args: argparse.Namespace) -> int:
    """``fjmanip campaign ROBOT --controller ... --vary NAME=SPEC ...``: an arm study."""
    from .campaign.arm_report import run_arm_study
    from .campaign.arm_study import ArmStudy
    from .campaign.space import space_from_specs
    from .errors import ParameterError

    if len(args.action) != 1 or args.study is not None:
        raise ParameterError(
            "campaign", " ".join(args.action) or args.study, "one ROBOT, or --study alone "
            "(fjmanip campaign ur5 --vary stiffness_scale=0.3:1.5:7)",
        )  # fmt: skip
    robot = args.action[0]
    laws = args.controller or ["dsac"]
    study = ArmStudy(
        robot, controller=laws[0], duration=args.duration, output=args.output or "joint",
        lock=args.lock, keep=args.keep or None, chain=args.chain, end_effector=args.end_effector,
        gravity=args.gravity, motor=args.motor, trajectory=args.trajectory or "demo",
        alpha=1.0 if args.alpha is None else args.alpha, base=args.base,
    )  # fmt: skip
    space = space_from_specs(args.vary, args.samples, args.seed, grid={"controller": laws})
    folder = Path(args.out) if args.out else Path("campaign_results") / Path(robot).stem
    result, table = run_arm_study(
        study, space, folder, executor=args.executor, workers=args.workers,
        scheduler=args.scheduler, keep_results=args.keep_results, progress=not args.quiet,
    )  # fmt: skip
    print(table)
    failed = sum(1 for r in result.iter_rows() if r["status"] == "failed")
    print(
        f"{robot}: {result.computed} runs computed, {result.skipped} already done, "
        f"{failed} failed, {result.wall_time_s:.1f} s -> {folder}/table.csv"
    )
    return 1 if failed else 0


def _campaign_action(args: argparse.Namespace) -> int:
    """``fjmanip campaign status DIR`` (exit 1 if a run failed), ``... export DIR [FILE]``."""
    from .campaign.runner import campaign_status, export_table
    from .errors import ParameterError

    action, *rest = args.action
    if action == "export" and len(rest) in (1, 2):
        print(f"wrote {export_table(*rest)}")
        return 0
    if action == "plot" and len(rest) in (1, 2):
        from .campaign.figures import plot_folder

        print(f"wrote {plot_folder(*rest, x=args.x, y=args.y, metric=args.metric)}")
        return 0
    if action != "status" or len(rest) != 1:
        raise ParameterError(
            "campaign", " ".join(args.action), "'status DIR', 'export DIR [FILE.csv|"
            "FILE.parquet]' or 'plot DIR [FILE.png] --x NAME [--y NAME] [--metric NAME]' "
            "(e.g. fjmanip campaign status campaign_results/paper-stiffness), or no "
            "argument and --study to run one",
        )  # fmt: skip
    st = campaign_status(rest[0])
    share = 100.0 * st.finished / st.runs if st.runs else 100.0
    where = f"running (process {st.writer})" if st.writer else "not running"
    print(f"{st.folder}: {st.finished} of {st.runs} runs recorded ({share:.1f} %), {where}")
    print("by status: " + (", ".join(f"{k} {v}" for k, v in sorted(st.counts.items())) or "-"))
    for row in st.problems[:_STATUS_LISTED]:
        params = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                           for k, v in row.items() if k not in
                           ("run_id", "status", "diverged_at_s", "diverged_quantity"))  # fmt: skip
        at = f" at {row['diverged_at_s']:.4g} s" if row.get("diverged_at_s") is not None else ""
        why = f" ({row['diverged_quantity']})" if row.get("diverged_quantity") else ""
        print(f"  run {row['run_id']} [{params}]: {row['status']}{at}{why}")
    if len(st.problems) > _STATUS_LISTED:
        print(f"  ... and {len(st.problems) - _STATUS_LISTED} more (table.csv, runs.sqlite)")
    return 1 if st.counts.get("failed") else 0


def _cmd_robots(args: argparse.Namespace) -> int:
    from .plant.arms import arm_names
    from .robot.resources import bundled_robot_names, example_robot_catalog

    if args.robot:
        return _robot_chains(args.robot)
    print("bundled:", ", ".join(bundled_robot_names()))
    print("with a bundled motor layer:", ", ".join(arm_names()))
    print("example-robot-data (name: joints; serial chains of 3 joints or more, as --chain):")
    import warnings

    from .errors import InertiaWarning

    with warnings.catch_warnings():  # a listing, not a load for use: `robots ROBOT` warns
        warnings.simplefilter("ignore", InertiaWarning)
        for name, path in example_robot_catalog().items():
            print(f"  {name}: {_chain_line(path)}")
    print("'fjmanip robots ROBOT' lists one robot's chains with their joints")
    return 0


def _cmd_cards(args: argparse.Namespace) -> int:
    from .motor.cards import card_names, card_text

    if args.card:
        print(card_text(args.card), end="")
        return 0
    import tomllib

    for name in card_names():
        card = tomllib.loads(card_text(name)).get("card", {})
        print(f"{name}: {card.get('name', '')}")
    print("'fjmanip cards CARD' prints one card with its source; use it as --motor CARD")
    return 0


def _cmd_excite(args: argparse.Namespace) -> int:
    from .identify.command import run_excite

    info = run_excite(args.robot, args.out, motor=args.motor, period=args.period,
                      harmonics=args.harmonics, amplitude=args.amplitude,
                      rate_limit=args.rate_limit, torque_limit=args.torque_limit,
                      cycles=args.cycles, seed=args.seed)  # fmt: skip
    conds = ", ".join(f"{c:.3g}" for c in info["condition_number"])
    inside = info["within_limits"]
    print(f"wrote {info['file']} ({info['cycles']} x {info['period_s']:g} s); regressor "
          f"condition number per joint {conds}; within the limits: {inside}")  # fmt: skip
    return 0 if info["within_limits"] else 3


#: The models ``identify --friction --model`` takes (``FRICTION_FIT_MODELS``'s keys, named
#: here so that the parser is built without importing the identification; a test checks).
FRICTION_MODEL_NAMES = ("coulomb_viscous", "stribeck", "lugre", "dahl")
#: Options of one identification mode only, with their defaults: the other refuses them.
_DRIVE_ONLY = {"gear_ratio": 1.0, "motor_side": False}
_FRICTION_ONLY = {"column": None, "harmonics": 0, "position_period": None, "load": False,
                  "motor": None}  # fmt: skip


def _refuse_other_mode(args: argparse.Namespace, options: dict[str, Any], mode: str) -> None:
    for key, default in options.items():
        if getattr(args, key) != default:
            raise ParameterError(f"--{key.replace('_', '-')}", getattr(args, key),
                                 f"left out: it has no effect {mode}")  # fmt: skip


def _cmd_identify_friction(args: argparse.Namespace) -> int:
    from .identify.friction import run_identify_friction

    _refuse_other_mode(args, _DRIVE_ONLY, "with --friction (link-side friction only)")
    models = [m for m in args.model.split(",")] if args.model else list(FRICTION_MODEL_NAMES)
    report = run_identify_friction(
        args.logs, args.out, models=models, robot=args.robot, gravity=args.gravity,
        motor=args.motor, validate_logs=args.validate or (), cutoff=args.cutoff,
        v_eps=args.v_eps, encoder_resolution=args.encoder_resolution,
        harmonics=args.harmonics, position_period=args.position_period, load=args.load,
        columns=args.column, name=args.name, figures=not args.no_figures,
    )  # fmt: skip
    for j in report["joints"]:
        for m, e in j["models"].items():
            val = e["validation_rms"]
            held = f", validation {', '.join(f'{v:.4g}' for v in val.values())} N·m" if val else ""
            mark = " (card)" if m == j["card_model"] else ""
            print(f"{j['joint']} {m}{mark}: rms {e['rms']:.4g} N·m{held}")
        for flag, why in j["flags"].items():
            print(f"fjmanip: {j['joint']} {j['card_model']}: {flag}: {why}", file=sys.stderr)
    if report["card_note"]:
        print(f"fjmanip: {report['card_note']}", file=sys.stderr)
    print(f"wrote {', '.join(report['files'])}")
    return 0 if report["status"] == "identified" else 3


def _cmd_frf(args: argparse.Namespace) -> int:
    from .identify.frf import run_frf

    report = run_frf(args.log, args.robot, args.out, motor=args.motor, segment=args.segment,
                     gear_ratio=args.gear_ratio, motor_side=args.motor_side,
                     cutoff=args.cutoff, figures=not args.no_figures)  # fmt: skip
    if report["model_note"]:
        print(f"fjmanip: {report['model_note']}", file=sys.stderr)
    for j in report["joints"]:
        data = j["resonance_data_hz"]
        model = j.get("resonance_model_hz")
        seen = "none in the coherent band" if data is None else f"{data:.4g} Hz"
        print(f"{j['joint']}: resonance {seen} (model "
              f"{'-' if model is None else f'{model:.4g} Hz'})")  # fmt: skip
    print(f"wrote {', '.join(report['files'])}")
    return 0 if all(j["resonance_data_hz"] is not None for j in report["joints"]) else 3


def _cmd_identify(args: argparse.Namespace) -> int:
    if args.friction:
        return _cmd_identify_friction(args)
    from .identify.command import run_identify

    _refuse_other_mode(args, _FRICTION_ONLY, "without --friction (the drive identification)")
    if args.robot is None:
        raise ParameterError("--robot", None, "given: the drive identification needs the "
                             "arm's link dynamics (--robot ROBOT)")  # fmt: skip
    if args.validate and len(args.validate) > 1:
        raise ParameterError("--validate", args.validate, "one held-out log without --friction")
    model = [m for m in args.model.split(",") if m] if args.model is not None else [
        "damping", "friction", "motor_friction"]  # fmt: skip
    report = run_identify(args.logs, args.robot, args.out, model=model,
                          validate_log=args.validate[0] if args.validate else None,
                          cutoff=20.0 if args.cutoff is None else args.cutoff,
                          v_eps=args.v_eps, encoder_resolution=args.encoder_resolution,
                          gear_ratio=args.gear_ratio, name=args.name, gravity=args.gravity,
                          figures=not args.no_figures, motor_side=args.motor_side)  # fmt: skip
    for j in report["joints"]:
        est = ", ".join(f"{k} {v:.4g}" for k, v in j["estimates"].items() if v is not None)
        print(f"{j['joint']}: {est}; condition number {j['condition_number']:.3g}")
        for k, why in j["unidentifiable"].items():
            print(f"fjmanip: not identified: {j['joint']}.{k}: {why}", file=sys.stderr)
    for warning in report.get("warnings", []):
        print(f"fjmanip: {warning}", file=sys.stderr)
    for flag, why in report.get("flags", {}).items():
        print(f"fjmanip: flagged: {flag}: {why}", file=sys.stderr)
    if "validation" in report:
        v = report["validation"]
        errs = ", ".join(f"{e:.3g}" for e in v["link_rms_error_rad"])
        print(f"validation on {v['log']}: link RMS error {errs} rad over {v['windows']} "
              f"open-loop windows of {v['horizon_s']:g} s")  # fmt: skip
    print(f"wrote {', '.join(report['files'])}")
    return 0 if report["identified"] else 3


def _chains_of(source: str) -> tuple[int, list[Any]]:
    """Joint count and serial chains of a URDF or a robot name, as the file has them."""
    from .robot.loading import build_model
    from .robot.resources import example_robot_catalog
    from .robot.tree import serial_chains

    known = example_robot_catalog() if not source.endswith(".urdf") else {}
    model = build_model(known.get(source, source))
    return model.nv, serial_chains(model)


def _chain_line(path: Any) -> str:
    try:
        n, chains = _chains_of(str(path))
    except FjmanipError as exc:
        return f"not loadable here ({exc})"
    arms = [c for c in chains if len(c.joints) >= 3]
    shown = ", ".join(f"{c.spec} ({len(c.joints)})" for c in arms[:6])
    more = f", +{len(arms) - 6} more" if len(arms) > 6 else ""
    return f"{n} joints" + (f"; {shown}{more}" if shown else "")


def _robot_chains(robot: str) -> int:
    n, chains = _chains_of(robot)
    print(f"{robot}: {n} joints, {len(chains)} serial chain(s)")
    for c in chains:
        print(f"  --chain {c.spec}  ({len(c.joints)} joints: {', '.join(c.joints)})")
    return 0


def _add_backend(parser: argparse.ArgumentParser) -> None:
    from .steppers.registry import BACKENDS

    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default="auto",
        help="plant stepper: compiled when built ('auto', default), 'native' or 'numpy'",
    )


def _whole_number(low: int, why: str) -> Callable[[str], int]:
    """An argparse type: a whole number >= ``low``; ``why`` ends the message otherwise."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{value}{why}")
        return value

    return parse


def _substeps(text: str) -> int | str:
    if text == "auto":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number or 'auto'") from None


def _names(text: str) -> list[str]:
    """A comma-separated list of joint names or patterns."""
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"{text!r} names no joint")
    return names


def _version() -> str:
    from . import __version__

    return f"fjmanip {__version__}"


def _add_paper(sub: Any) -> None:
    """The ``fjmanip paper`` subcommand."""
    p = sub.add_parser(
        "paper",
        help="run the paper's benchmark cases and compare with its figures",
        description="Run the paper's benchmark (Sec. VI) and write results, figures and "
        "summary.json. Ctrl-C keeps and summarises the finished cases.",
    )
    p.add_argument("--out", default="paper_results", help="output folder (default: %(default)s)")
    p.add_argument(
        "--cases",
        nargs="*",
        default=None,
        help="cases as PLANT-CONTROLLER (e.g. nominal-dsac soft-dmsac), a plant or a "
        "controller alone; PLANT is nominal, soft, nonlinear, nonlinear:consistent (the "
        "nonlinear plant with the rotor inertia on M) or rigid (the nominal plant's rigid "
        "limit). Default: the paper's six",
    )
    p.add_argument(
        "--substeps",
        type=_substeps,
        default="auto",
        help="RK4 steps per 1 ms sample, or 'auto' (default: from the fastest plant mode)",
    )
    p.add_argument(
        "--duration", type=float, default=None, help="simulated time per case, s (default: 60)"
    )
    _add_backend(p)
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument(
        "--animate", action="store_true", help="also write an MP4 (or GIF) of each case, at 4x"
    )
    p.add_argument(
        "--gains",
        choices=("paper", "leaky"),
        default="paper",
        help="'paper': Sec. VI exactly (default); 'leaky': the retuned variant with "
        "sigma_e = 0.3 1/s (fjmanip.paper.leaky_gains)",
    )
    p.set_defaults(func=_cmd_paper)


def _add_arm_options(p: argparse.ArgumentParser) -> None:
    """The options that choose and equip an arm (``simulate``, an arm ``campaign``)."""
    p.add_argument(
        "--output",
        default=None,
        help="'joint' (default) or 'task:x,y,z,rx,ry,rz' (any subset, as many as joints)",
    )
    p.add_argument(
        "--keep", type=_names, action="extend", default=[], metavar="JOINT[,JOINT...]",
        help="keep only these joints (names or shell patterns such as 'arm_left_*', "
        "comma-separated, repeatable) and lock the rest: an arm of a larger robot",
    )  # fmt: skip
    p.add_argument(
        "--chain", default=None, metavar="BASE_LINK:TIP_FRAME",
        help="keep only the joints between a link and a frame below it; TIP_FRAME is then "
        "the end effector ('fjmanip robots ROBOT' lists a robot's chains)",
    )  # fmt: skip
    p.add_argument(
        "--lock", type=_names, action="extend", default=[], metavar="JOINT[,JOINT...]",
        help="joints to lock at their neutral position (names or shell patterns, "
        "comma-separated, repeatable)",
    )  # fmt: skip
    p.add_argument(
        "--base", default="fixed", metavar="fixed|free-floating[:MASS]",
        help="the arm's base: fixed (default), or free-floating on a representative "
        "spacecraft (a cube of 10x the arm's mass, or MASS kg)",
    )  # fmt: skip
    p.add_argument("--end-effector", default=None, metavar="FRAME", help="end-effector frame")
    p.add_argument(
        "--gravity",
        action="store_true",
        help="gravity on (-z) with model-based compensation g(q) (off: space, as the paper)",
    )
    p.add_argument(
        "--trajectory",
        default=None,
        help="'demo' (default: a smooth path fitted to the arm) or a CSV of rows t, x1..xm",
    )
    p.add_argument(
        "--motor", default=None, metavar="FILE.toml|CARD[,CARD...]",
        help="motor-layer file, or actuator cards (one for every joint, or one per joint; "
        "'fjmanip cards' lists them)",
    )  # fmt: skip
    p.add_argument(
        "--alpha", type=float, default=None,
        help="output gain alpha, 1/s (default: 1; the paper's case keeps its own)",
    )  # fmt: skip


def _add_simulate(sub: Any) -> None:
    """The ``fjmanip simulate`` subcommand."""
    p = sub.add_parser(
        "simulate",
        help="one closed-loop run on any arm, with gains designed for it",
        description="One closed-loop run. On the paper's arm with no other choice: the "
        "paper's case (its plant, gains, square, 60 s). On any other arm, or with an output, "
        "trajectory or motor file: a flexible model of the arm (its bundled or a "
        "representative motor layer), a demo path fitted to it, and DSAC/DMSAC gains "
        "designed from the nominal model and verified in closed loop (any other law: "
        "designed by its rule on DMSAC's arm). Writes DIR/result.npz, figures and "
        "DIR/summary.json.",
    )
    p.add_argument("robot", help="a URDF path, or a bundled or example-robot-data name")
    p.add_argument(
        "--controller",
        choices=ARM_LAWS,
        default="dsac",
        help="the law: the composite DSAC (23) or DMSAC (24), or a baseline designed by "
        "its rule on DMSAC's arm (default: %(default)s)",
    )
    _add_arm_options(p)
    p.add_argument(
        "--plant",
        default=None,
        help="on the paper's arm: its nominal, soft or nonlinear plant (default: nominal)",
    )
    p.add_argument(
        "--duration", type=float, default=None, help="simulated time, s (default: the arm's)"
    )
    p.add_argument("--dt", type=float, default=1e-3, help="sample period, s (default: %(default)s)")
    p.add_argument(
        "--substeps",
        type=_substeps,
        default="auto",
        help="RK4 steps per sample, or 'auto' (default: from the fastest plant mode)",
    )
    _add_backend(p)
    p.add_argument(
        "--sensors",
        default=None,
        metavar="WORD+WORD",
        help="what the robot measures (default: the whole state): words of link-encoders, "
        "motor-encoders, torque-sensors, tachometers|differences|estimated and "
        "nicosia-tomei|kalman joined by '+', e.g. motor-encoders; the controller then "
        "gets only that, the rest from an observer",
    )
    p.add_argument(
        "--observer-start",
        default=None,
        metavar="Z",
        help="the state observer's first prediction [q, θ, q̇, θ̇] (4n numbers, commas; "
        "write --observer-start=-0.9,... when it begins with a minus; needs --sensors with "
        "an observer; default: the plant's start)",
    )
    p.add_argument("--out", default="fjmanip_run", help="output folder (default: %(default)s)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--animate", action="store_true", help="also write DIR/result.mp4")
    p.add_argument(
        "--replay", action="store_true", help="also write DIR/result.html, a 3-D replay (meshcat)"
    )
    p.set_defaults(func=_cmd_simulate)


def _add_animate(sub: Any) -> None:
    """The ``fjmanip animate`` subcommand."""
    p = sub.add_parser(
        "animate",
        help="a saved result as a video, a frame or a 3-D HTML replay",
        description="Render a saved result: OUTPUT .mp4 or .gif (video), .png (the frame "
        "at --at) or .html (a self-contained 3-D replay).",
    )
    p.add_argument("result", help="a result file (.npz) written by fjmanip")
    p.add_argument("output", help="the file to write: .mp4, .gif, .png or .html")
    p.add_argument("--speed", type=float, default=4.0, help="speed-up over real time (default: 4)")
    p.add_argument("--fps", type=float, default=20.0, help="frames per second (default: 20)")
    p.add_argument("--at", type=float, default=0.0, help="time of the .png frame, s (default: 0)")
    p.set_defaults(func=_cmd_animate)


def _add_compare(sub: Any) -> None:
    """The ``fjmanip compare`` subcommand."""
    p = sub.add_parser(
        "compare",
        help="every controller designed on the nominal plant, on off-nominal scenarios",
        description="Test the paper's robustness claim: DSAC, DMSAC and three baselines, "
        "all designed on the nominal plant of the paper's arm, on the soft, nonlinear and "
        "rigid plants, payload capture, stiffness degradation, torque saturation and noise, "
        "and with the drive made real: backlash, Stribeck and LuGre friction, hysteresis, "
        "and two published actuator cards in place of the paper's motor layer.",
    )
    p.add_argument("--out", default="compare_results", help="output folder (default: %(default)s)")
    p.add_argument(
        "--scenarios", nargs="*", default=None, metavar="SCENARIO",
        help="scenario names (default: all; an unknown one is refused with the list)",
    )  # fmt: skip
    p.add_argument("--controllers", nargs="*", default=None, help="controller names (default: all)")
    p.add_argument(
        "--duration", type=float, default=None, help="simulated time per run, s (default: 60)"
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument(
        "--no-check",
        action="store_true",
        help="skip the rerun of each case from a start 1e-10 rad away that marks the rows "
        "whose figures depend on rounding (half the time; the table then prints them all)",
    )
    p.add_argument("--animate", action="store_true", help="also write an MP4 (or GIF) of every run")
    p.set_defaults(func=_cmd_compare)


def _add_campaign(sub: Any) -> None:
    """The ``fjmanip campaign`` subcommand."""
    p = sub.add_parser(
        "campaign",
        help="parameter sweeps and Monte-Carlo studies (local processes or Dask)",
        description="Run a campaign study; an interrupted one resumes from its folder. "
        "'fjmanip campaign status DIR' prints a folder's progress and its failures so far "
        "(while it runs too); it exits 1 if a run failed. 'fjmanip campaign export DIR "
        "[FILE]' writes its rows as .parquet (default DIR/table.parquet) or .csv; "
        "'fjmanip campaign plot DIR [FILE] --x NAME [--y NAME] [--metric NAME]' draws a "
        "stability map of any metric over one or two parameters, a panel per controller.",
    )
    p.add_argument(
        "action",
        nargs="*",
        metavar="ROBOT | status DIR | export DIR [FILE] | plot DIR [FILE]",
        help="ROBOT: an arm study of that arm (--controller, --vary, the arm options of "
        "'fjmanip simulate'); status/export/plot: report on, export or draw the campaign "
        "in DIR",
    )
    p.add_argument(
        "--x", default=None, help="plot: the parameter across (default: the first varied)"
    )
    p.add_argument("--y", default=None, help="plot: a second parameter, up (colour: the metric)")
    p.add_argument(
        "--metric", default="rms_error",
        help="plot: the column shown (default: rms_error; any of table.csv's numbers)",
    )  # fmt: skip
    p.add_argument(
        "--study",
        choices=("paper", "paper-stiffness", "paper-montecarlo"),
        default=None,
        help="paper-stiffness: k in 50-2000 N·m/rad x gain scale; paper-montecarlo: "
        "±30 %% stiffness, ±20 %% link mass; paper: both (default, without ROBOT)",
    )
    p.add_argument(
        "--controller", type=_names, default=None, metavar="LAW[,LAW]",
        help="an arm study's laws, designed once on the nominal plant: dsac, dmsac, and "
        "fixed_gain (frozen from a nominal DMSAC run), motor_pd, model_based, "
        "feedback_linearization (joint space), torque_pbc, torque_impedance "
        "(default: dsac)",
    )  # fmt: skip
    p.add_argument(
        "--vary", action="append", default=[], metavar="NAME=SPEC",
        help="an arm study's parameter and its values: a,b,c | a:b:n | a:b:n:log | "
        "uniform(a,b) | loguniform(a,b) | normal(mean,std[,low,high]); repeatable "
        "(names: fjmanip.campaign.ARM_PARAMETERS, NAME[i] for joint i)",
    )  # fmt: skip
    _add_arm_options(p)
    p.add_argument(
        "--out", default=None,
        help="output folder (default: campaign_results, or campaign_results/ROBOT)",
    )  # fmt: skip
    p.add_argument("--executor", choices=("local", "dask"), default="local",
                    help="local processes (default) or a Dask cluster")  # fmt: skip
    p.add_argument(
        "--workers",
        type=_whole_number(1, " workers: give 1 or more"),
        default=None,
        help="worker processes (default: cores)",
    )
    p.add_argument("--scheduler", default=None, help="Dask scheduler address, tcp://HOST:PORT")
    p.add_argument(
        "--duration", type=float, default=None, help="simulated time per run, s (default: 60)"
    )
    p.add_argument(
        "--samples",
        type=_whole_number(1, ": give 1 or more samples"),
        default=30,
        help="Monte-Carlo samples per controller (per grid point in an arm study)",
    )
    p.add_argument(
        "--seed",
        type=_whole_number(0, ": a seed is a whole number >= 0"),
        default=0,
        help="the campaign's seed, >= 0 (default: 0)",
    )
    p.add_argument("--keep-results", action="store_true", help="also save every run's result")
    p.set_defaults(func=_cmd_campaign)


def _add_robots(sub: Any) -> None:
    """The ``fjmanip robots`` subcommand."""
    p = sub.add_parser(
        "robots",
        help="list the robots known by name and their serial chains",
        description="Without ROBOT: every robot known by name, with its serial chains (the "
        "arms of a larger robot). With ROBOT: its chains and their joints, as --chain "
        "and --keep take them.",
    )
    p.add_argument("robot", nargs="?", default=None, help="a robot name or URDF path")
    p.set_defaults(func=_cmd_robots)


def _add_cards(sub: Any) -> None:
    """The ``fjmanip cards`` subcommand."""
    p = sub.add_parser(
        "cards",
        help="list the bundled actuator cards (drive parameters with their sources)",
        description="Without CARD: the bundled actuator cards. With CARD: its TOML, with "
        "its source and what it was measured from. A card goes on every joint with "
        "--motor CARD, or one per joint with --motor CARD1,CARD2,...",
    )
    p.add_argument("card", nargs="?", default=None, help="a card name")
    p.set_defaults(func=_cmd_cards)


def _add_identify(sub: Any) -> None:
    """The ``fjmanip excite`` and ``fjmanip identify`` subcommands."""
    p = sub.add_parser(
        "excite",
        help="design an excitation trajectory that makes a drive identifiable",
        description="A periodic joint trajectory (finite Fourier series) within the rate and "
        "torque limits and the URDF's joint limits, of least identification-regressor "
        "condition number per unit of spring deflection, written as a t, q1..qn CSV that "
        "'fjmanip simulate --trajectory' and a real controller can follow. Exit 3 when "
        "the optimum leaves a limit.",
    )
    p.add_argument("robot", help="a URDF path, or a bundled or example-robot-data name")
    p.add_argument("--out", required=True, metavar="FILE.csv", help="the trajectory to write")
    p.add_argument("--motor", default=None, metavar="FILE.toml|CARD[,CARD...]",
                   help="the prior drive (default: a representative one)")  # fmt: skip
    p.add_argument("--period", type=float, default=10.0, help="s (default: %(default)s)")
    p.add_argument("--harmonics", type=int, default=5, help="(default: %(default)s)")
    p.add_argument(
        "--amplitude", type=float, default=0.8,
        help="largest excursion from the centre, rad (default: %(default)s)",
    )  # fmt: skip
    p.add_argument("--rate-limit", type=float, default=2.0, help="rad/s (default: %(default)s)")
    p.add_argument("--torque-limit", type=float, default=None, help="N·m (default: none)")
    p.add_argument("--cycles", type=int, default=2, help="periods written (default: %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="optimiser starts (default: %(default)s)")
    p.set_defaults(func=_cmd_excite)
    p = sub.add_parser(
        "identify",
        help="fit a drive (stiffness, damping, friction, backlash, rotor inertia), or with "
        "--friction a joint's friction from torque-sensor logs",
        description="Fit each joint's drive to logs (CSV: t, q_J, qm_J, tau_J[, tauj_J] per "
        "joint J, link-side SI units; or fjmanip results .npz), with the link dynamics "
        "from the URDF. Writes DIR/report.json and, when every parameter is identified, "
        "DIR/card.toml (use it as --motor) and DIR/identify.png. Exit 3 when the logs do "
        "not identify a parameter (the report names it and why). With --friction: fit "
        "link-side friction models to joint-torque-sensor logs (CSV or .csv.gz: t, q_J, "
        "optional dq_J, and tauf_J, the friction torque, or tauj_J, the raw reading, with "
        "--robot); jittered stamps are used as logged and gaps split the log; writes "
        "DIR/report.json, DIR/card.toml (with --robot) and DIR/friction.png; exit 3 when "
        "the card's model is flagged (stick-slip, coloured residual, a parameter at its "
        "bound or undetermined, gravity left out).",
    )
    p.add_argument("logs", nargs="+", metavar="LOG", help="logs to fit to")
    p.add_argument("--robot", default=None,
                   help="a URDF path, or a robot name (required without --friction)")  # fmt: skip
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--friction", action="store_true",
                   help="identify link-side friction from joint-torque-sensor logs")  # fmt: skip
    p.add_argument(
        "--model", default=None, metavar="ELEMENT[,ELEMENT...]",
        help="besides rotor inertia and stiffness: damping, friction (link side), "
        "motor_friction, backlash, stribeck, motor_stribeck, stribeck_exponent, lugre, "
        "motor_lugre, three_slope, hysteresis, link_inertia (the links' inertial "
        "parameters, with linear elements) (default: damping,friction,motor_friction); "
        f"with --friction: models among {', '.join(FRICTION_MODEL_NAMES)} (default: all)",
    )  # fmt: skip
    p.add_argument("--validate", default=None, action="extend", nargs="+", metavar="LOG",
                   help="held-out logs to check on (one without --friction)")  # fmt: skip
    p.add_argument("--cutoff", type=float, default=None,
                   help="derivative filter cut-off, Hz (default: 20; with --friction 20 or a "
                   "fifth of the sample rate, the lower)")  # fmt: skip
    p.add_argument("--v-eps", type=float, default=None,
                   help="friction sign regularisation, rad/s (default: from the data, three "
                   "times the rate signal's noise)")  # fmt: skip
    p.add_argument(
        "--gravity",
        action="store_true",
        help="the logs were taken under gravity: the rigid-body model includes g(q)",
    )
    p.add_argument(
        "--gear-ratio", type=float, default=1.0,
        help="N: written in the card, and with --motor-side used to read the logs",
    )  # fmt: skip
    p.add_argument("--motor-side", action="store_true",
                   help="the logs' qm_ and tau_ columns are the motor's own (motor radians, "
                   "motor torque), turned link-side with --gear-ratio")  # fmt: skip
    p.add_argument("--column", action="extend", nargs="+", default=None, metavar="NAME=HEADER",
                   help="--friction: read the file's HEADER as NAME (t, q_J, dq_J, tauf_J, "
                   "tauj_J); several after one --column, or --column repeated")  # fmt: skip
    p.add_argument("--harmonics", type=int, default=0,
                   help="--friction: order of a Fourier series in q fitted beside the model "
                   "(cogging, ripple, the rigid model's residual) (default: 0)")  # fmt: skip
    p.add_argument("--position-period", type=float, default=None,
                   help="--friction: the harmonics' base period, rad (default: twice the "
                   "logged span of q)")  # fmt: skip
    p.add_argument("--load", action="store_true",
                   help="--friction: fit a Coulomb level growing with |tau_J| (needs --robot "
                   "and every joint's q)")  # fmt: skip
    p.add_argument("--encoder-resolution", type=float, default=0.0,
                   help="one link encoder count, rad: the least quantisation v_eps is taken "
                   "from (default: read from the data alone)")  # fmt: skip
    p.add_argument("--motor", default=None, metavar="FILE.toml|CARD",
                   help="--friction: the card's rotor and spring (default: the representative "
                   "drive of --robot)")  # fmt: skip
    p.add_argument("--name", default="identified", help="the card's name")
    p.add_argument("--no-figures", action="store_true", help="skip the figure")
    p.set_defaults(func=_cmd_identify)
    p = sub.add_parser(
        "frf",
        help="a drive log's measured frequency response against the identified model's",
        description="The non-parametric frequency response of each joint (H1 estimate, "
        "Welch averaging) from the motor torque to the link and the motor angle, with its "
        "coherence, beside the model's (--motor, or the rotor inertia, stiffness and "
        "damping identified from the same log), and the resonance in each. Writes "
        "DIR/report.json, DIR/frf.csv and DIR/frf.png (a Bode figure).",
    )
    p.add_argument("log", metavar="LOG", help="a drive log (CSV as for identify, or .npz)")
    p.add_argument("--robot", required=True, help="a URDF path, or a robot name")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--motor", default=None, metavar="FILE.toml|CARD",
                   help="the model's drive (default: identified from the log)")  # fmt: skip
    p.add_argument(
        "--segment",
        type=float,
        default=4.0,
        help="Welch segment, s: the resolution is 1/segment (default: %(default)s)",
    )
    p.add_argument(
        "--cutoff",
        type=float,
        default=20.0,
        help="the identification's filter cut-off, Hz (default: %(default)s)",
    )
    p.add_argument(
        "--gear-ratio", type=float, default=1.0, help="with --motor-side, N (default: %(default)s)"
    )
    p.add_argument(
        "--motor-side",
        action="store_true",
        help="the log's qm and tau are the motor's own readings",
    )
    p.add_argument("--no-figures", action="store_true", help="skip frf.png")
    p.set_defaults(func=_cmd_frf)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``fjmanip`` command."""
    p = argparse.ArgumentParser(prog="fjmanip", description=_DESCRIPTION)
    p.add_argument("--version", action="version", version=_version())
    sub = p.add_subparsers(dest="command", required=True)
    adders = (_add_paper, _add_simulate, _add_animate, _add_compare, _add_campaign, _add_robots,
              _add_cards, _add_identify)  # fmt: skip
    for add in adders:
        add(sub)
    for command in sub.choices.values():  # on every subcommand, after its own options
        talk = command.add_argument_group("output")
        talk.add_argument(
            "-q",
            "--quiet",
            action="store_true",
            help="warnings and errors only: no progress bar or progress lines",
        )
        talk.add_argument("-v", "--verbose", action="count", default=0,
                          help="more detail (-vv: debugging)")  # fmt: skip
    return p


def _interrupted(args: argparse.Namespace) -> str:
    """The one line printed on Ctrl-C."""
    summary = Path(getattr(args, "out", "") or ".") / "summary.json"
    if args.command == "paper" and summary.is_file():
        try:
            done = json.loads(summary.read_text())
        except (OSError, ValueError):
            done = {}
        if done.get("interrupted"):
            n = len(done["cases"])
            return f"fjmanip: interrupted; {n} finished case(s) summarised in {summary}"
    return "fjmanip: interrupted"


def _one_line_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: Any = None,
    line: str | None = None,
) -> None:
    """Print a warning as one line, ``fjmanip: warning: ...`` (no source line)."""
    _log.warning("fjmanip: warning (%s): %s", category.__name__, message)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``fjmanip`` command.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (``sys.argv[1:]`` by default).

    Returns
    -------
    int
        0 on success, 1 when a simulation diverged, 2 on an fjmanip error, 130 on
        Ctrl-C.
    """
    from .progress import configure_logging

    args = build_parser().parse_args(argv)
    configure_logging(-1 if args.quiet else max(0, args.verbose - 1))
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _one_line_warning
            return int(args.func(args))
    except FjmanipError as exc:
        print(f"fjmanip: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(_interrupted(args), file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. piped into head: the reader has what it wanted
        sys.stderr.close()
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
