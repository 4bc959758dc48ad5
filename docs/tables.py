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
import functools
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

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
    "real_friction_claims",
    "real_friction_dir",
    "real_friction_file_rms",
    "real_friction_reports",
    "real_friction_speeds",
    "real_friction_table",
    "tables",
    "write",
]

ROOT = Path(__file__).resolve().parents[1]
#: The pages that carry generated tables: the README and every Markdown page of the docs.
PAGES: tuple[Path, ...] = (ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md")))
#: A block: its opening marker, its text (none of it a marker; empty in a new page), its end.
_BLOCK = re.compile(r"(<!-- table: (\S+) -->\n)((?:(?!<!-- ).)*?)(\n?<!-- /table -->)", re.S)


def blocks(pages: Sequence[Path] = PAGES) -> list[tuple[Path, str, str]]:
    """Every generated-table block of ``pages``: (page, table name, its text)."""
    return [(p, m.group(2), m.group(3)) for p in pages for m in _BLOCK.finditer(p.read_text())]


def write(fresh: dict[str, str], pages: Sequence[Path] = PAGES) -> list[Path]:
    """Replace every block of ``pages`` whose table is in ``fresh``; the pages changed."""
    changed = []
    for page in pages:
        old = page.read_text()
        new = _BLOCK.sub(
            lambda m: m.group(1) + fresh.get(m.group(2), m.group(3)) + "\n<!-- /table -->", old
        )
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
    "real-friction": lambda d: real_friction_table(real_friction_reports(figures=True)),
    "real-friction-claims": lambda d: real_friction_claims(real_friction_reports(figures=True)),
    "real-friction-speeds": lambda d: real_friction_speeds(real_friction_reports(figures=True)),
}

#: The shared real logs (``shared/data/real-friction`` beside the project, or
#: ``$FJMANIP_REAL_FRICTION``): file stem → (joint column, the group it is validated in).
REAL_FRICTION_LOGS = {
    "franka_joint2_slow": ("q2", "franka"),
    "franka_joint2_middle": ("q2", "franka"),
    "franka_joint2_high": ("q2", "franka"),
    "fairino_S": ("q3", "fairino joint 3"),
    "fairino_zhixian": ("q3", "fairino joint 3"),
    "fairino_luoxuan": ("q2", "fairino joint 2"),
    "fairino_yuanhu": ("q1", "fairino joint 1"),
}
#: The published classical fits of each log (RMS, N·m; None: diverged), from the data's
#: README (the NNFM paper's repository): CV, Dahl, Stribeck, LuGre.
REAL_FRICTION_PUBLISHED = {
    "franka_joint2_slow": (0.206, 0.215, 0.199, 0.265),
    "franka_joint2_middle": (0.357, 0.366, 0.350, 0.356),
    "franka_joint2_high": (0.326, 0.351, 0.353, None),
    "fairino_S": (1.97, 47.3, 1.92, 11.3),
    "fairino_luoxuan": (6.06, 14.4, 6.06, 14.0),
    "fairino_yuanhu": (5.66, 8.62, 5.71, 8.78),
    "fairino_zhixian": (1.96, 11.9, 1.92, 5.49),
}


def real_friction_dir() -> Path:
    """Where the shared real friction logs are (they are not part of the project)."""
    import os

    env = os.environ.get("FJMANIP_REAL_FRICTION")
    return Path(env) if env else ROOT.parent / "shared" / "data" / "real-friction"


def real_friction_file_rms(stem: str) -> dict[str, float | None]:
    """RMS of the log file's own model columns (the authors' fits) against its friction, N·m.

    Parameters
    ----------
    stem : str
        A key of :data:`REAL_FRICTION_LOGS`.

    Returns
    -------
    dict
        CV, Dahl, Stribeck, LuGre → RMS (None where the column is missing or not finite).
    """
    import csv
    import gzip

    col = REAL_FRICTION_LOGS[stem][0]
    with gzip.open(real_friction_dir() / f"{stem}.csv.gz", "rt") as fh:
        rows = list(csv.reader(fh))
    head = [h.strip() for h in rows[0]]
    body = [r for r in rows[1:] if r]
    y = np.array([float(r[head.index(f"{col}_tau_J_compensate")]) for r in body])
    out: dict[str, float | None] = {}
    for name in ("CV", "Dahl", "Stribeck", "LuGre"):
        try:
            x = np.array([float(r[head.index(name)]) for r in body])
        except (ValueError, IndexError):
            out[name] = None
            continue
        with np.errstate(over="ignore"):
            rms = float(np.sqrt(np.mean((x - y) ** 2))) if np.all(np.isfinite(x)) else np.inf
        out[name] = rms if np.isfinite(rms) else None  # a fit that diverged
    return out


@functools.cache
def real_friction_reports(figures: bool = False) -> dict[str, dict[str, Any]]:
    """``fjmanip identify --friction`` on each shared real log, validated on its group's others.

    Run once per process (the three real-friction tables read the same runs).

    Parameters
    ----------
    figures : bool, optional
        Copy each log's figure to ``benchmarks/results/friction/<log>.png`` (the docs').

    Returns
    -------
    dict
        File stem → the report (:func:`fjmanip.identify.friction.run_identify_friction`).
    """
    import shutil
    import tempfile

    from fjmanip.identify.friction import run_identify_friction

    where = real_friction_dir()
    out = {}
    for stem, (col, group) in REAL_FRICTION_LOGS.items():
        others = [s for s, (_, g) in REAL_FRICTION_LOGS.items() if g == group and s != stem]
        columns = ["t=time", f"q_joint={col}", f"dq_joint=d{col}",
                   f"tauf_joint={col}_tau_J_compensate"]  # fmt: skip
        with tempfile.TemporaryDirectory() as tmp:
            out[stem] = run_identify_friction(
                [where / f"{stem}.csv.gz"], tmp, columns=columns, figures=figures,
                validate_logs=[where / f"{s}.csv.gz" for s in others],
            )  # fmt: skip
            if figures:
                folder = ROOT / "benchmarks" / "results" / "friction"
                folder.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(Path(tmp) / "friction.png", folder / f"{stem}.png")
    return out


def _mean(d: dict[str, float]) -> float:
    return float(np.mean(list(d.values())))


def real_friction_claims(reports: dict[str, dict[str, Any]] | None = None) -> str:
    """Per log: the best physical fit against the best classical one, and the cross-checks.

    Parameters
    ----------
    reports : dict, optional
        :func:`real_friction_reports`'s (run when not given).
    """
    reports = real_friction_reports() if reports is None else reports
    out = [
        "| log | best fit here (N·m) | best published | best of the file's columns | "
        "card model | its validation, re-zeroed | plain LS of that class, as fitted / "
        "re-zeroed |",
        "|---|---|---|---|---|---|---|",
    ]
    for stem, report in reports.items():
        joint = report["joints"][0]
        models = joint["models"]
        best = min(models, key=lambda m: models[m]["rms"])
        pub = min(x for x in REAL_FRICTION_PUBLISHED[stem] if x is not None)
        own = min(x for x in real_friction_file_rms(stem).values() if x is not None)
        card = models[joint["card_model"]]
        if card["validation_rms"]:
            val = f"{_mean(card['validation_rms']):.3f}"
            plain = (
                f"{_mean(card['plain_validation_rms']):.3f} / "
                f"{_mean(card['plain_validation_rms_rezeroed']):.3f}"
            )
        else:
            val = plain = "—"
        out.append(
            f"| {stem} | {models[best]['rms']:.3f} ({best}) | {pub:.3g} | {own:.3g} | "
            f"{joint['card_model']} | {val} | {plain} |"
        )
    return "\n".join(out)


def real_friction_speeds(reports: dict[str, dict[str, Any]] | None = None) -> str:
    """The Franka joint's Coulomb–viscous fit at each speed: how its friction moves.

    Parameters
    ----------
    reports : dict, optional
        :func:`real_friction_reports`'s (run when not given).
    """
    reports = real_friction_reports() if reports is None else reports
    names = ("coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg", "offset")
    out = [
        "| log | " + " | ".join(f"{n} ± σ" for n in names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for stem, report in reports.items():
        if not stem.startswith("franka"):
            continue
        fit = report["joints"][0]["models"]["coulomb_viscous"]
        p, se = fit["parameters"], fit["standard_errors"]
        out.append(f"| {stem} | " + " | ".join(f"{p[n]:.3f} ± {se[n]:.3f}" for n in names) + " |")
    return "\n".join(out)


def real_friction_table(reports: dict[str, dict[str, Any]] | None = None) -> str:
    """Each model's fit and cross-validation RMS on the shared real logs (N·m).

    Parameters
    ----------
    reports : dict, optional
        :func:`real_friction_reports`'s (run when not given).
    """
    reports = real_friction_reports() if reports is None else reports
    names = ("coulomb_viscous", "dahl", "stribeck", "lugre")
    out = [
        "| log | model | fit RMS | published fit | the file's model column | plain LS fit | "
        "validation RMS, re-zeroed (plain LS as fitted / re-zeroed) | offset (N·m) | flags |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for stem, report in reports.items():
        models = report["joints"][0]["models"]
        own = real_friction_file_rms(stem)
        for name, pub, col in zip(
            names, REAL_FRICTION_PUBLISHED[stem], ("CV", "Dahl", "Stribeck", "LuGre"), strict=True
        ):
            mine = own[col]
            e = models[name]
            val = (
                "; ".join(
                    f"{k.split('.')[0]} {v:.3f} ({e['plain_validation_rms'][k]:.3f} / "
                    f"{e['plain_validation_rms_rezeroed'][k]:.3f})"
                    for k, v in e["validation_rms"].items()
                )
                or "—"
            )
            mark = " (card)" if name == report["joints"][0]["card_model"] else ""
            out.append(
                f"| {stem} | {name}{mark} | {e['rms']:.3f} | "
                f"{'diverged' if pub is None else f'{pub:.3g}'} | "
                f"{'diverged' if mine is None else f'{mine:.3g}'} | {e['plain_rms']:.3f} | {val} | "
                f"{e['parameters']['offset']:+.3f} | {', '.join(e['flags']) or '—'} |"
            )
    return "\n".join(out)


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
