"""The ``fjmanip`` command: ``paper``, ``simulate``, ``compare``, ``campaign``, ``robots``."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from .errors import FjmanipError

__all__ = ["build_parser", "main"]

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

    def log(msg: str) -> None:
        print(msg, flush=True)

    summary = run_paper(
        args.out,
        cases,
        substeps=args.substeps,
        figures=not args.no_figures,
        log=log,
        duration=args.duration,
        variant=args.gains,
        backend=args.backend,
        animate=args.animate,
    )
    print(
        f"wrote {args.out}/summary.json ({len(summary['cases'])} cases, "
        f"{summary['wall_time_s']:.1f} s)"
    )
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    import numpy as np

    from .api import simulate
    from .controllers import DMSAC, DSAC
    from .errors import SimulationDiverged
    from .io import ensure_directory
    from .paper.preset import paper_dmsac_gains, paper_dsac_gains

    out = Path(args.output)
    ensure_directory(out.parent if str(out.parent) else Path("."))  # before simulating
    # the paper's gains: the only gain set this command offers so far
    ctrl = DSAC(paper_dsac_gains()) if args.controller == "dsac" else DMSAC(paper_dmsac_gains())
    try:
        res = simulate(
            args.robot,
            ctrl,
            plant=args.plant,
            duration=args.duration,
            dt=args.dt,
            substeps=args.substeps,
            backend=args.backend,
        )
    except SimulationDiverged as exc:
        path = exc.result.save(out)
        print(f"fjmanip: {exc}; partial result -> {path}", file=sys.stderr)
        return 1
    path = res.save(out)
    print(
        f"{args.robot} {args.plant or 'default plant'} {args.controller}: {len(res)} samples, "
        f"max |tau| = {np.abs(res.tau).max(0).round(2).tolist()} N·m -> {path}"
    )
    if args.animate:
        print("wrote", res.animate(path.with_suffix(".mp4")))
    if args.replay:
        print("wrote", res.replay(path.with_suffix(".html")))
    return 0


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

    def log(msg: str) -> None:
        print(msg, flush=True)

    summary = run_compare(
        args.out,
        args.scenarios,
        args.controllers,
        duration=args.duration,
        figures=not args.no_figures,
        log=log,
        animate=args.animate,
    )
    print(compare_table(summary))
    print(f"wrote {args.out}/compare.json, compare.md ({summary['wall_time_s']:.1f} s)")
    return 0


def _cmd_campaign(args: argparse.Namespace) -> int:
    from .campaign import STUDIES, run_study

    names = list(STUDIES) if args.study == "paper" else [args.study]
    for name in names:
        folder = Path(args.out) / name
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


def _cmd_robots(_: argparse.Namespace) -> int:
    from .plant.arms import arm_names
    from .robot.resources import ERD_ROBOTS, bundled_robot_names

    print("bundled:", ", ".join(bundled_robot_names()))
    print("example-robot-data:", ", ".join(sorted(ERD_ROBOTS)))
    print("with a bundled motor layer:", ", ".join(arm_names()))
    return 0


def _add_backend(parser: argparse.ArgumentParser) -> None:
    from .steppers.registry import BACKENDS

    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default="auto",
        help="plant stepper: compiled when built ('auto', default), 'native' or 'numpy'",
    )


def _substeps(text: str) -> int | str:
    if text == "auto":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number or 'auto'") from None


def _version() -> str:
    from . import __version__

    return f"fjmanip {__version__}"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``fjmanip`` command."""
    p = argparse.ArgumentParser(prog="fjmanip", description=_DESCRIPTION)
    p.add_argument("--version", action="version", version=_version())
    sub = p.add_subparsers(dest="command", required=True)
    pp = sub.add_parser(
        "paper",
        help="run the paper's benchmark cases and compare with its figures",
        description="Run the paper's benchmark (Sec. VI) and write results, figures and "
        "summary.json. Ctrl-C keeps and summarises the finished cases.",
    )
    pp.add_argument("--out", default="paper_results", help="output folder (default: %(default)s)")
    pp.add_argument(
        "--cases",
        nargs="*",
        default=None,
        help="cases as PLANT-CONTROLLER (e.g. nominal-dsac soft-dmsac), a plant or a "
        "controller alone; PLANT is nominal, soft, nonlinear, nonlinear:consistent (the "
        "nonlinear plant with the rotor inertia on M) or rigid (the nominal plant's rigid "
        "limit). Default: the paper's six",
    )
    pp.add_argument(
        "--substeps",
        type=_substeps,
        default="auto",
        help="RK4 steps per 1 ms sample, or 'auto' (default: from the fastest plant mode)",
    )
    pp.add_argument(
        "--duration", type=float, default=None, help="simulated time per case, s (default: 60)"
    )
    _add_backend(pp)
    pp.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    pp.add_argument(
        "--animate", action="store_true", help="also write an MP4 (or GIF) of each case, at 4x"
    )
    pp.add_argument(
        "--gains",
        choices=("paper", "leaky"),
        default="paper",
        help="'paper': Sec. VI exactly (default); 'leaky': the retuned variant with "
        "sigma_e = 0.3 1/s (fjmanip.paper.leaky_gains)",
    )
    pp.set_defaults(func=_cmd_paper)
    ps = sub.add_parser(
        "simulate",
        help="one closed-loop run on a robot",
        description="One closed-loop run with the paper's DSAC or DMSAC gains.",
    )
    ps.add_argument("robot", help="a URDF path, or a bundled or example-robot-data name")
    ps.add_argument(
        "--controller",
        choices=("dsac", "dmsac"),
        default="dsac",
        help="the composite law: DSAC (23) or DMSAC (24) (default: %(default)s)",
    )
    ps.add_argument(
        "--plant",
        default=None,
        help="the paper's nominal, soft or nonlinear plant on every joint; default: the "
        "arm's own (the paper's nominal plant on its arm, else a bundled motor layer)",
    )
    ps.add_argument(
        "--duration", type=float, default=None, help="simulated time, s (default: the arm's)"
    )
    ps.add_argument(
        "--dt", type=float, default=1e-3, help="sample period, s (default: %(default)s)"
    )
    ps.add_argument(
        "--substeps",
        type=_substeps,
        default="auto",
        help="RK4 steps per sample, or 'auto' (default: from the fastest plant mode)",
    )
    _add_backend(ps)
    ps.add_argument(
        "--output", default="result.npz", help="result file, .npz (default: %(default)s)"
    )
    ps.add_argument("--animate", action="store_true", help="also write OUTPUT.mp4 (or .gif)")
    ps.add_argument(
        "--replay", action="store_true", help="also write OUTPUT.html, a 3-D replay (meshcat)"
    )
    ps.set_defaults(func=_cmd_simulate)
    pa = sub.add_parser(
        "animate",
        help="a saved result as a video, a frame or a 3-D HTML replay",
        description="Render a saved result: OUTPUT .mp4 or .gif (video), .png (the frame "
        "at --at) or .html (a self-contained 3-D replay).",
    )
    pa.add_argument("result", help="a result file (.npz) written by fjmanip")
    pa.add_argument("output", help="the file to write: .mp4, .gif, .png or .html")
    pa.add_argument("--speed", type=float, default=4.0, help="speed-up over real time (default: 4)")
    pa.add_argument("--fps", type=float, default=20.0, help="frames per second (default: 20)")
    pa.add_argument("--at", type=float, default=0.0, help="time of the .png frame, s (default: 0)")
    pa.set_defaults(func=_cmd_animate)
    pc = sub.add_parser(
        "compare",
        help="every controller designed on the nominal plant, on off-nominal scenarios",
        description="Test the paper's robustness claim: DSAC, DMSAC and three baselines, "
        "all designed on the nominal plant of the paper's arm, on the soft, nonlinear and "
        "rigid plants, payload capture, stiffness degradation, torque saturation and noise.",
    )
    pc.add_argument("--out", default="compare_results", help="output folder (default: %(default)s)")
    pc.add_argument("--scenarios", nargs="*", default=None, help="scenario names (default: all)")
    pc.add_argument(
        "--controllers", nargs="*", default=None, help="controller names (default: all)"
    )
    pc.add_argument(
        "--duration", type=float, default=None, help="simulated time per run, s (default: 60)"
    )
    pc.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    pc.add_argument(
        "--animate", action="store_true", help="also write an MP4 (or GIF) of every run"
    )
    pc.set_defaults(func=_cmd_compare)
    pk = sub.add_parser(
        "campaign",
        help="parameter sweeps and Monte-Carlo studies (local processes or Dask)",
        description="Run a campaign study; an interrupted one resumes from its folder.",
    )
    pk.add_argument(
        "--study",
        choices=("paper", "paper-stiffness", "paper-montecarlo"),
        default="paper",
        help="paper-stiffness: k in 50-2000 N·m/rad x gain scale; paper-montecarlo: "
        "±30 %% stiffness, ±20 %% link mass; paper: both (default)",
    )
    pk.add_argument(
        "--out", default="campaign_results", help="output folder (default: %(default)s)"
    )
    pk.add_argument("--executor", choices=("local", "dask"), default="local",
                    help="local processes (default) or a Dask cluster")  # fmt: skip
    pk.add_argument("--workers", type=int, default=None, help="worker processes (default: cores)")
    pk.add_argument("--scheduler", default=None, help="Dask scheduler address, tcp://HOST:PORT")
    pk.add_argument(
        "--duration", type=float, default=None, help="simulated time per run, s (default: 60)"
    )
    pk.add_argument("--samples", type=int, default=30, help="Monte-Carlo samples per controller")
    pk.add_argument("--seed", type=int, default=0, help="the campaign's seed (default: 0)")
    pk.add_argument("--keep-results", action="store_true", help="also save every run's result")
    pk.set_defaults(func=_cmd_campaign)
    pr = sub.add_parser("robots", help="list the robots known by name")
    pr.set_defaults(func=_cmd_robots)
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
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except FjmanipError as exc:
        print(f"fjmanip: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(_interrupted(args), file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
