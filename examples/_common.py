"""What the examples share: their command line, ideal model and report (not a library API).

The examples use the paper's second-order ideal model (ω_n = 10 rad/s, ζ = 0.9) and its
α = 0.5 1/s on every arm, so that their runs compare with the paper's benchmark.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

import fjmanip
from fjmanip.analysis.report import format_summary, run_summary
from fjmanip.result.figures import save_case_figures

#: The examples' output gain α (1/s) and ideal model (rad/s, damping ratio).
ALPHA, OMEGA_N, ZETA = 0.5, 10.0, 0.9


def example_arguments(
    doc: str, duration: float, argv: Sequence[str] | None = None
) -> argparse.Namespace:
    """The examples' command line: ``--out DIR`` (figures) and ``--duration S``."""
    parser = argparse.ArgumentParser(description=doc.strip().splitlines()[0])
    parser.add_argument("--out", default="example_output", help="folder for the figures")
    parser.add_argument("--duration", type=float, default=duration, help="simulated time, s")
    return parser.parse_args(argv)


def ideal_model(output: fjmanip.Output) -> fjmanip.IdealModel:
    """The examples' second-order ideal model for ``output``."""
    return fjmanip.IdealModel.second_order(output.dim, OMEGA_N, ZETA, output.alpha)


def simulate_and_report(
    title: str,
    prefix: str,
    plant: fjmanip.FlexibleJointPlant,
    controller: Any,
    output: fjmanip.Output,
    out_dir: str,
    **simulate_kwargs: Any,
) -> fjmanip.SimulationResult:
    """Run :func:`fjmanip.simulate`, print the run's summary and write its figures.

    ``controller`` must expose ``gains.kv`` (the composite controllers do) for the
    boundary-layer check. Figures go to ``out_dir`` as ``{prefix}_*.png``.
    """
    result = fjmanip.simulate(
        plant, controller, output=output, ideal_model=ideal_model(output), **simulate_kwargs
    )
    print(format_summary(title, run_summary(result, plant, output, controller.gains.kv)))
    traj = simulate_kwargs.get("trajectory")
    show = traj if output.dim == 2 and hasattr(traj, "vertices") else None
    for path in save_case_figures(result, show, out_dir, prefix, title):
        print("wrote", path)
    return result
