"""The generated tables of the README and the documentation pages, regenerated from runs.

``python docs/tables.py`` (from the project's root, fjmanip installed) runs the six cases
with the paper's gains and with the
``leaky`` variant, the robustness comparison of :mod:`fjmanip.paper.compare`, the two
campaign studies of :mod:`fjmanip.campaign.studies`, the arm batteries, the free-floating
sweeps and the identification loop of :mod:`fjmanip.identify.demo`, and prints each as a
Markdown table (:data:`TABLES`). The README and the pages of ``docs/`` carry them between
``<!-- table: NAME -->`` and ``<!-- /table -->`` markers (:func:`blocks` finds them);
``python docs/tables.py --write`` rewrites every such block in place, and a slow test
(``tests/test_readme_tables.py``) checks that they are what this code prints. This file is
not part of the installed package: it is how the project's own pages are made.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from fjmanip.analysis.stability import boundary_layer
from fjmanip.arm_laws import ARM_LAWS
from fjmanip.arm_run import BATTERY, LARGER_ROBOT_ARMS, LAW_ARMS, OTHER_ARMS, run_battery
from fjmanip.campaign.arm_report import run_arm_study
from fjmanip.campaign.arm_study import ArmStudy
from fjmanip.campaign.space import space_from_specs
from fjmanip.campaign.studies import run_study
from fjmanip.identify.demo import quanser_loop
from fjmanip.paper.benchmark import ALL_CASES, CaseOutcome, run_case
from fjmanip.paper.compare import compare_table, number_cell, run_compare
from fjmanip.paper.floating import CONTROLLER_FACTORS, floating_table, free_floating_sweep
from fjmanip.paper.preset import (
    PAPER,
    PAPER_REPORTED,
    paper_dmsac_gains,
    paper_dsac_gains,
    paper_initial_configuration,
    paper_plant,
)

__all__ = [
    "PAGES",
    "TABLES",
    "VOLATILE_COLUMN",
    "arm_table",
    "blocks",
    "boundary_layer_table",
    "comparison_table",
    "identify_table",
    "leaky_table",
    "main",
    "tables",
    "write",
]

ROOT = Path(__file__).resolve().parents[1]
#: The pages that carry generated tables: the README and every Markdown page of the docs.
PAGES: tuple[Path, ...] = (ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md")))
_BLOCK = re.compile(r"(<!-- table: (\S+) -->\n)(.*?)(\n<!-- /table -->)", re.S)


def blocks(pages: Sequence[Path] = PAGES) -> list[tuple[Path, str, str]]:
    """Every generated-table block of ``pages``: (page, table name, its text)."""
    return [(p, m.group(2), m.group(3)) for p in pages for m in _BLOCK.finditer(p.read_text())]


def write(fresh: dict[str, str], pages: Sequence[Path] = PAGES) -> list[Path]:
    """Replace every block of ``pages`` whose table is in ``fresh``; the pages changed."""
    changed = []
    for page in pages:
        old = page.read_text()
        new = _BLOCK.sub(lambda m: m.group(1) + fresh.get(m.group(2), m.group(3)) + m.group(4), old)
        if new != old:
            page.write_text(new)
            changed.append(page)
    return changed


def _case(o: CaseOutcome) -> str:
    return f"{o.plant} {o.controller.upper()}"


def comparison_table(outcomes: Sequence[CaseOutcome]) -> str:
    """The implementation against the paper's reported figures, one row per case.

    Parameters
    ----------
    outcomes : sequence of CaseOutcome
        The cases, run with the paper's gains.
    """
    rows = [
        "| case | this project: overshoot 1, 2, 3 (m) | paper | peak τ (N·m) | paper "
        "| peak τ, t > 1 s | paper | RMS path error (m) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for o in outcomes:
        s = o.summary()
        p = PAPER_REPORTED.get((o.plant.split(":")[0], o.controller), {})
        paper = (
            number_cell(p.get("overshoot_m"), 3),
            number_cell(p.get("peak_torque_Nm"), 1),
            number_cell(p.get("peak_torque_after_1s_Nm"), 1),
        )
        if s["status"] == "ok":
            ours = (
                number_cell(s["overshoot_m"], 3),
                number_cell(s["peak_torque_Nm"], 1),
                number_cell(s["peak_torque_after_1s_Nm"], 1),
                f"{s['rms_error_m']:.3f}",
            )
        else:
            ours = (f"diverges at {s['diverged_at_s']:.2f} s", "—", "—", "—")
        rows.append(
            f"| {_case(o)} | {ours[0]} | {paper[0]} | {ours[1]} | {paper[1]} | {ours[2]} "
            f"| {paper[2]} | {ours[3]} |"
        )
    return "\n".join(rows)


def leaky_table(outcomes: Sequence[CaseOutcome]) -> str:
    """The ``leaky`` gain variant on the six cases.

    Parameters
    ----------
    outcomes : sequence of CaseOutcome
        The cases, run with the leaky gains.
    """
    rows = [
        "| case | overshoot 1, 2, 3 (m) | peak τ, t > 1 s (N·m) | RMS path error (m) |",
        "|---|---|---|---|",
    ]
    for o in outcomes:
        s = o.summary()
        if s["status"] == "ok":
            rows.append(
                f"| {_case(o)} | {number_cell(s['overshoot_m'], 3)} "
                f"| {number_cell(s['peak_torque_after_1s_Nm'], 1)} | {s['rms_error_m']:.3f} |"
            )
        else:
            rows.append(f"| {_case(o)} | diverges at {s['diverged_at_s']:.2f} s | — | — |")
    return "\n".join(rows)


def boundary_layer_table() -> str:
    """Eigenvalues of (16) closed by (19) at the square's first corner, and ε."""
    q = paper_initial_configuration()
    rows = [
        "| plant | K_v (N·m·s/rad) | eigenvalues (1/s) | slowest decay (1/s) | ε |",
        "|---|---|---|---|---|",
    ]
    for case in ("nominal", "soft"):
        for kv in (paper_dmsac_gains().kv[0], paper_dsac_gains().kv[0]):
            r = boundary_layer(paper_plant(case), q, kv, omega_slow=PAPER.omega_n)
            lam = sorted(r.eigenvalues, key=lambda z: (round(z.real, 6), z.imag))
            text = ", ".join(
                f"{z.real:.1f}" if abs(z.imag) < 1e-9 else f"{z.real:.1f} {z.imag:+.1f}j"
                for z in lam
            )
            rows.append(
                f"| {case} | {kv:.0f} | {text} | {-r.slowest_decay:.1f} | {r.epsilon:.2f} |"
            )
    return "\n".join(rows)


def arm_table(rows: Sequence[dict[str, Any]]) -> str:
    """One row per arm and law of :func:`fjmanip.arm_run.run_battery`.

    The worst component's RMS error after the transient as a share of its travel, peak
    torque, ε, the frozen loop's gain margin, sub-steps, the design's verification runs,
    the demo's duration and the wall time of the run (the last column varies by machine).

    Parameters
    ----------
    rows : sequence of dict
        The battery's rows.
    """
    out = [
        "| arm | joints | output | law | status | worst RMS error / travel | peak τ (N·m) "
        "| ε | gain margin | sub-steps | design runs | simulated (s) | wall (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["status"] == "refused":
            out.append(
                f"| {r['label']} | — | {r['output']} | {r['law'].upper()} | refused: "
                f"{r['reason']} |" + " — |" * 8
            )
            continue
        c = r["checks"]
        out.append(
            f"| {r['label']} | {r['n_joints']} | {r['output']} | "
            f"{r['law'].upper()} | {r['status']} | {100 * r['worst_rms_share']:.2f} % | "
            f"{_peak_effort(r)} | {c['epsilon']:.3f} | "
            f"{c['frozen_loop_gain_margin']:g} | {r['substeps']} | {len(r['refinement'])} | "
            f"{r['duration_s']:g} | {r['wall_time_s']:.2f} |"
        )
    return "\n".join(out)


def laws_table(rows: Sequence[dict[str, Any]]) -> str:
    """One row per arm and law of :func:`fjmanip.arm_run.run_battery` over every law.

    The worst component's RMS error after the transient as a share of its travel, the peak
    torque and the wall time of the run (the last column varies by machine); a law that
    refuses the arm, with its reason.

    Parameters
    ----------
    rows : sequence of dict
        The battery's rows.
    """
    out = [
        "| arm | output | law | status | worst RMS error / travel | peak τ (N·m) | wall (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["status"] == "refused":
            why = r["reason"].partition(": ")[2] or r["reason"]
            out.append(f"| {r['label']} | {r['output']} | {r['law']} | refused: {why} | — | — "
                       "| — |")  # fmt: skip
            continue
        if r["diverged_at_s"] is not None:
            when = f"diverges at {r['diverged_at_s']:.2f} s"
            out.append(f"| {r['label']} | {r['output']} | {r['law']} | {when} | — | — "
                       f"| {r['wall_time_s']:.2f} |")  # fmt: skip
            continue
        out.append(
            f"| {r['label']} | {r['output']} | {r['law']} | {r['status']} | "
            f"{100 * r['worst_rms_share']:.2f} % | {_peak_effort(r)} | {r['wall_time_s']:.2f} |"
        )
    return "\n".join(out)


def _peak_effort(row: dict[str, Any]) -> str:
    """The largest joint effort of a run, with its unit when it is a force (N)."""
    joint = max(row["peak_effort"], key=lambda j: row["peak_effort"][j])
    unit = row["effort_units"][joint]
    return f"{row['peak_effort'][joint]:.3g}" + ("" if unit == "N·m" else f" {unit}")


#: The free-floating sweep's laws: the paper's and the baselines it names. The later laws
#: of ``fjmanip compare`` (the impedance, feedback linearisation, the corrected composite)
#: run on the Python engine on a free base, minutes of the regeneration; they are left out.
FLOATING_CONTROLLERS = ("dsac", "dmsac", "fixed_gain", "motor_pd", "model_based", "torque_pbc")

#: Per table, the column that varies from machine to machine (wall time), by index.
VOLATILE_COLUMN: dict[str, int] = {
    "any-arm": -1,
    "any-arm-laws": -1,
    "other-arms": -1,
    "larger-robots": -1,
    "free-floating": -1,
    "free-floating-controllers": -1,
}


#: The README's arm study: ``fjmanip campaign ur5 --controller dsac,dmsac --vary
#: stiffness_scale=0.3:1.5:7 --vary payload_mass=0,1,2`` (and the same with ``--gravity``).
ARM_STUDY = ("ur5", ["dsac", "dmsac"], ["stiffness_scale=0.3:1.5:7", "payload_mass=0,1,2"])

#: The campaigns guide's baselines on that arm under gravity: ``fjmanip campaign ur5
#: --gravity --controller`` with every law of ``ARM_LAWS`` ``--vary
#: stiffness_scale=0.5,1,1.5 --vary payload_mass=0,1,2``.
ARM_BASELINES = ("ur5", list(ARM_LAWS), ["stiffness_scale=0.5,1,1.5", "payload_mass=0,1,2"])


def manifold_table(duration: float | None) -> str:
    """The paper's laws on the nominal plant, without and with the manifold correction.

    Beside them the same laws on the rigid limit (13)–(14): the quasi-steady state the
    correction moves the flexible loop towards.

    Parameters
    ----------
    duration : float, optional
        Run length, s (the paper's by default).
    """
    rows = [
        "| law | plant | overshoot 1, 2, 3 (m) | paper | RMS path error (m) "
        "| peak τ, t > 1 s (N·m) |",
        "|---|---|---|---|---|---|",
    ]
    for law in ("dmsac", "dsac"):
        runs = (
            ("nominal", run_case("nominal", law, duration=duration)),
            ("nominal", run_case("nominal", law, duration=duration, manifold_correction=True)),
            ("rigid", run_case("rigid", law, duration=duration)),
        )
        paper = number_cell(PAPER_REPORTED.get(("nominal", law), {}).get("overshoot_m"), 3)
        for plant, o in runs:
            s = o.summary()
            name = o.controller.upper().replace("+MANIFOLD", " + manifold")
            if s["status"] != "ok":
                rows.append(f"| {name} | {plant} | diverges at {s['diverged_at_s']:.2f} s "
                            f"| {paper} | — | — |")  # fmt: skip
                continue
            rows.append(
                f"| {name} | {plant} | {number_cell(s['overshoot_m'], 3)} | {paper} "
                f"| {s['rms_error_m']:.3f} | {number_cell(s['peak_torque_after_1s_Nm'], 1)} |"
            )
    return "\n".join(rows)


def _arm_study(
    duration: float | None,
    gravity: bool = False,
    study: tuple[str, list[str], list[str]] = ARM_STUDY,
) -> str:
    robot, laws, vary = study
    space = space_from_specs(vary, grid={"controller": laws})
    study = ArmStudy(robot, controller=laws[0], duration=duration, gravity=gravity)
    return run_arm_study(study, space, None, progress=False)[1]


def _runs(variant: str, duration: float | None) -> list[CaseOutcome]:
    return [run_case(p, c, duration=duration, variant=variant) for p, c in ALL_CASES]


#: The README tables by marker name, each built from fresh runs (``duration`` in s).
TABLES: dict[str, Callable[[float | None], str]] = {
    "paper-comparison": lambda d: comparison_table(_runs("paper", d)),
    "leaky": lambda d: leaky_table(_runs("leaky", d)),
    "boundary-layer": lambda d: boundary_layer_table(),
    "manifold-correction": manifold_table,
    "compare": lambda d: compare_table(run_compare(None, duration=d, log=lambda _: None)),
    "campaign-stiffness": lambda d: run_study("paper-stiffness", None, duration=d, progress=False)[
        1
    ],
    "campaign-montecarlo": lambda d: run_study(
        "paper-montecarlo", None, duration=d, progress=False
    )[1],
    "campaign-arm": lambda d: _arm_study(d),
    "campaign-arm-gravity": lambda d: _arm_study(d, gravity=True),
    "campaign-arm-baselines": lambda d: _arm_study(d, gravity=True, study=ARM_BASELINES),
    "any-arm": lambda d: arm_table(run_battery(BATTERY)),
    "other-arms": lambda d: arm_table(run_battery(OTHER_ARMS)),
    "larger-robots": lambda d: arm_table(run_battery(LARGER_ROBOT_ARMS)),
    "any-arm-laws": lambda d: laws_table(run_battery(LAW_ARMS, ARM_LAWS)),
    "free-floating": lambda d: floating_table(free_floating_sweep(duration=d)),
    "free-floating-controllers": lambda d: floating_table(
        free_floating_sweep(CONTROLLER_FACTORS, duration=d, controllers=FLOATING_CONTROLLERS)
    ),
    "identify": lambda d: identify_table(quanser_loop()),
}


def identify_table(rows: Sequence[dict[str, Any]]) -> str:
    """The identification loop on the Quanser card (:func:`fjmanip.identify.demo.quanser_loop`).

    Parameters
    ----------
    rows : sequence of dict
        Its rows.
    """
    out = [
        "| case | parameter | truth | estimate ± standard error | error |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        if r["parameter"] == "validation":
            cell = (f"link RMS error {1e3 * r['link_rms_error_rad']:.1f} mrad over "
                    f"{r['windows']} open-loop windows of 1 s (the link moves "
                    f"{r['link_rms_motion_rad']:.2f} rad RMS)")  # fmt: skip
            out.append(f"| {r['case']} | held-out excitation | — | {cell} | — |")
            continue
        if r["estimate"] is None:
            out.append(f"| {r['case']} | {r['parameter']} | {r['truth']:.3g} | not identified: "
                       f"{r['why']} | — |")  # fmt: skip
            continue
        err = 100 * (r["estimate"] - r["truth"]) / r["truth"]
        out.append(f"| {r['case']} | {r['parameter']} | {r['truth']:.3g} | "
                   f"{r['estimate']:.3g} ± {r['stderr']:.1g} | {err:+.1f} % |")  # fmt: skip
    return "\n".join(out)


def tables(duration: float | None = None) -> dict[str, str]:
    """Every README table, regenerated.

    Parameters
    ----------
    duration : float, optional
        Override the 60 s runs, s (for quick looks; the README uses the full runs).
    """
    return {name: make(duration) for name, make in TABLES.items()}


def main(argv: Sequence[str] | None = None) -> int:
    """Print the tables as Markdown, each between its markers, or write them into the pages.

    Parameters
    ----------
    argv : sequence of str, optional
        ``[--duration S] [--write] [NAME ...]``.
    """
    parser = argparse.ArgumentParser(prog="python docs/tables.py", description=__doc__)
    parser.add_argument("names", nargs="*", metavar="NAME", help=f"tables: {', '.join(TABLES)}")
    parser.add_argument("--duration", type=float, default=None, help="override the 60 s, s")
    parser.add_argument("--write", action="store_true", help="rewrite the pages' blocks")
    args = parser.parse_args(argv)
    unknown = sorted(set(args.names) - set(TABLES))
    if unknown:
        parser.error(f"unknown table(s) {', '.join(unknown)}; known: {', '.join(TABLES)}")
    fresh = {n: TABLES[n](args.duration) for n in (args.names or TABLES)}
    if args.write:
        for page in write(fresh):
            print("wrote", page.relative_to(ROOT))
        return 0
    for name, text in fresh.items():
        print(f"<!-- table: {name} -->\n{text}\n<!-- /table -->\n")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
