"""Command line: ``fjmanip paper``, ``fjmanip simulate``, ``fjmanip robots``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from .errors import FjmanipError

__all__ = ["main"]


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
    from .paper.preset import paper_dmsac_gains, paper_dsac_gains

    # the paper's gains: the only gain set this command offers so far
    ctrl = DSAC(paper_dsac_gains()) if args.controller == "dsac" else DMSAC(paper_dmsac_gains())
    res = simulate(
        args.robot,
        ctrl,
        plant=args.plant,
        duration=args.duration,
        dt=args.dt,
        substeps=args.substeps,
        backend=args.backend,
    )
    path = res.save(args.output)
    print(
        f"{args.robot} {args.plant or 'default plant'} {args.controller}: {len(res)} samples, "
        f"max |tau| = {np.abs(res.tau).max(0).round(2).tolist()} N·m -> {path}"
    )
    return 0


def _cmd_robots(_: argparse.Namespace) -> int:
    from .robot.resources import ERD_ROBOTS, bundled_robot_names

    print("bundled:", ", ".join(bundled_robot_names()))
    print("example-robot-data:", ", ".join(sorted(ERD_ROBOTS)))
    return 0


def _add_backend(parser: argparse.ArgumentParser) -> None:
    from .steppers.registry import BACKENDS

    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default="auto",
        help="plant stepper: compiled when built ('auto', default), 'native' or 'numpy'",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser."""
    p = argparse.ArgumentParser(prog="fjmanip", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    pp = sub.add_parser("paper", help="run the paper's benchmark cases and compare")
    pp.add_argument("--out", default="paper_results", help="output folder (default: %(default)s)")
    pp.add_argument(
        "--cases",
        nargs="*",
        default=None,
        help="cases as PLANT-CONTROLLER (e.g. nominal-dsac soft-dmsac), a plant or a "
        "controller alone; PLANT may be nominal:consistent-style for the nonlinear "
        "variant 'nonlinear:consistent'. Default: all six",
    )
    pp.add_argument("--substeps", type=int, default=1, help="RK4 steps per 1 ms sample")
    pp.add_argument("--duration", type=float, default=None, help="override the 60 s run")
    _add_backend(pp)
    pp.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    pp.add_argument(
        "--gains",
        choices=("paper", "leaky"),
        default="paper",
        help="'paper': Sec. VI exactly (default); 'leaky': the retuned variant with "
        "sigma_e = 0.3 (fjmanip.paper.leaky_gains)",
    )
    pp.set_defaults(func=_cmd_paper)
    ps = sub.add_parser("simulate", help="one closed-loop run on any robot")
    ps.add_argument("robot", help="URDF path, bundled or example-robot-data name")
    ps.add_argument("--controller", choices=("dsac", "dmsac"), default="dsac")
    ps.add_argument(
        "--plant",
        default=None,
        help="the paper's nominal, soft or nonlinear plant on every joint; default: the "
        "arm's own (the paper's nominal plant on its arm, else a bundled motor layer)",
    )
    ps.add_argument(
        "--duration", type=float, default=None, help="simulated time, s (default: the arm's)"
    )
    ps.add_argument("--dt", type=float, default=1e-3, help="sample period, s")
    ps.add_argument("--substeps", type=int, default=1)
    _add_backend(ps)
    ps.add_argument("--output", default="result.npz")
    ps.set_defaults(func=_cmd_simulate)
    pr = sub.add_parser("robots", help="list the robots known by name")
    pr.set_defaults(func=_cmd_robots)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``fjmanip`` command."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except FjmanipError as exc:
        print(f"fjmanip: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
