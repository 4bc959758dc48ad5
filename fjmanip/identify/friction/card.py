"""The identified friction as an actuator card: the joint's drive with the fitted ``[friction]``.

A friction log identifies the link-side friction only; a card that ``--motor`` reads also
needs a rotor inertia and a spring. They come from a base drive: the arm's representative
one (:func:`~fjmanip.plant.representative_motor_layer`, from ``--robot``) or a motor file
or card (``--motor``), the joint's own entry of each. The card says which in its notes.
The terms a motor layer has no place for — the sensor's offset, the position harmonics,
the load term — are left out of the card and named in its notes with their sizes; the
report keeps them. Dahl's model is written as the LuGre model it equals (F_s = F_c,
σ1 = 0).

Each card is checked by reading it back (:func:`fjmanip.motor.config.motor_layer_from_dict`)
before it is written.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from datetime import date
from pathlib import Path
from typing import Any

import numpy as np

from ...io import atomic_write_text
from ...motor.config import motor_layer_from_dict
from ...motor.friction import FRICTION_MODELS
from ...motor.layer import MotorLayer
from ...motor.stiffness import STIFFNESS_MODELS

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["friction_card_text", "write_friction_card"]


def _entry(value: Any, i: int, n: int) -> float:
    return float(np.broadcast_to(np.atleast_1d(np.asarray(value, float)), (n,))[i])


def _number(x: float) -> str:
    return f"{float(x):.10g}"


def _joined(value: Any, index: list[int], n: int) -> str:
    return ", ".join(_number(_entry(value, i, n)) for i in index)


def _table(lines: list[str], name: str, table: Mapping[str, Any]) -> None:
    lines += ["", f"[{name}]"]
    for key, value in table.items():
        lines.append(
            f'{key} = "{value}"'
            if isinstance(value, str)
            else f"{key} = [{', '.join(_number(v) for v in value)}]"
        )


def friction_card_text(
    joints: list[str],
    tables: list[Mapping[str, Any]],
    base: MotorLayer,
    base_index: list[int],
    *,
    name: str,
    sources: list[str],
    base_name: str,
    left_out: list[str],
) -> str:
    """A card (TOML) for the joints: the base drive's entries and each joint's friction.

    Parameters
    ----------
    joints : list of str
        The joints, one entry each in the card.
    tables : list of mapping
        Each joint's ``[friction]`` table (one model for all).
    base : MotorLayer
        The base drive.
    base_index : list of int
        Each joint's index in ``base``.
    name : str
        The card's name.
    sources : list of str
        The logs.
    base_name : str
        Where the base drive came from (for the notes).
    left_out : list of str
        The fitted terms the card cannot hold, as text.
    """
    n = base.n
    models = {t["model"] for t in tables}
    assert len(models) == 1, "one friction model per card"
    lines = [
        "# An actuator card of friction identified by fjmanip identify --friction "
        "(link-side values).",
        "[card]",
        f'name = "{name}"',
        f'source = "fjmanip identify --friction, {date.today().isoformat()}, from '
        f'{", ".join(Path(s).name for s in sources)}"',
        f'measured_from = "joint-torque sensor logs of {", ".join(joints)}"',
        f'notes = "[friction] identified; rotor inertia, gear ratio, [stiffness] and any '
        f"[motor_friction] are "
        f"{base_name}, not identified. Left out (in report.json): "
        f'{"; ".join(left_out) or "nothing"}"',
        "",
        "[motor]",
        f"rotor_inertia = [{_joined(base.rotor_inertia, base_index, n)}]",
        f"gear_ratio = [{_joined(base.gear_ratio, base_index, n)}]",
    ]
    for key in ("damping",):
        vals = [_entry(getattr(base, key), i, n) for i in base_index]
        if any(v > 0 for v in vals):
            lines.append(f"{key} = [{', '.join(_number(v) for v in vals)}]")
    stiff = base.stiffness
    stiff_name = next(k for k, cls in STIFFNESS_MODELS.items() if cls is type(stiff))
    st: dict[str, Any] = {"model": stiff_name}
    for key in type(stiff).toml_keys or ():
        st[key] = [_entry(getattr(stiff, key), i, n) for i in base_index]
    _table(lines, "stiffness", st)
    mf = base.motor_friction
    if mf is not None and not getattr(mf, "is_zero", False) and type(mf).toml_keys:
        mname = next(k for k, cls in FRICTION_MODELS.items() if cls is type(mf))
        mt: dict[str, Any] = {"model": mname}
        for key in type(mf).toml_keys or ():
            mt[key] = [_entry(getattr(mf, key), i, n) for i in base_index]
        _table(lines, "motor_friction", mt)
    fr: dict[str, Any] = {"model": next(iter(models))}
    for key in tables[0]:
        if key != "model":
            fr[key] = [float(t[key]) for t in tables]
    _table(lines, "friction", fr)
    text = "\n".join(lines) + "\n"
    motor_layer_from_dict(tomllib.loads(text), source="the identified card")  # reads back
    return text


def write_friction_card(path: str | Path, text: str) -> Path:
    """Write a card's text atomically.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.
    text : str
        :func:`friction_card_text`'s.
    """
    p = Path(path)
    atomic_write_text(p, text)
    return p
