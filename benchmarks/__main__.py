"""Entry point: ``python -m benchmarks [SUITE|all] [--repeat N]`` (suites: :data:`SUITES`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import (
    against,
    baselines,
    build,
    campaign,
    drives,
    engines,
    events,
    floating,
    friction_fit,
    paper_cases,
    scaling,
    startup,
    urdf_parse,
)
from .common import write_json

SUITES = {
    "paper": paper_cases.run,
    "baselines": baselines.run,
    "engines": engines.run,
    "events": events.run,
    "scaling": scaling.run,
    "campaign": campaign.run,
    "floating": floating.run,
    "drives": drives.run,
    "friction": friction_fit.run,
    "startup": startup.run,
    "against": against.run,
    "urdf": urdf_parse.run,
    "build": build.run,
}


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    parser.add_argument("suite", nargs="?", default="all", choices=[*SUITES, "all"])
    parser.add_argument("--repeat", type=int, default=3, help="repeats per figure")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results"))
    args = parser.parse_args()
    names = list(SUITES) if args.suite == "all" else [args.suite]
    for name in names:
        print(f"\n== {name} (repeat {args.repeat})", flush=True)
        payload = SUITES[name](args.repeat)
        path = Path(args.out) / f"{name}.json"
        write_json(path, payload)
        print(f"wrote {path}", flush=True)


if __name__ == "__main__":
    main()
