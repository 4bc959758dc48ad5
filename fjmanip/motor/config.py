"""Reading motor-layer parameters from TOML.

Format (every array has one entry per joint; a scalar is repeated)::

    [motor]
    rotor_inertia = [1.0, 1.0]      # J_m, kg m^2
    joints = ["joint1", "joint2"]   # optional: the arm's actuated joints, in order; a plant
                                    # on an arm with other joints is refused
    coupling = "none"               # "none" | "constant" | "rotor_bodies"
    rotor_on_link_inertia = false   # with coupling = "constant" only
    damping = 0.0                   # transmission damping d, N m s/rad (optional)
    backlash = 0.0                  # dead-zone half-width b, rad (optional)
    backlash_smoothing = 0.0        # its smoothing width, rad; 0: exact (optional)
    gear_ratio = 1.0                # N (optional): motor encoder N q_m, motor torque tau/N
    side = "link"                   # or "motor": rotor_inertia, damping, backlash and the
                                    # [stiffness], [motor_friction], [hysteresis] tables
                                    # are motor-side (datasheet) values, reflected by N

    [stiffness]
    model = "linear"                # or "cubic_soft_windup", "three_slope"
    k = [500.0, 500.0]              # N m/rad  (linear)
    # series = [k_gear, k_bar]      # (linear) massless stages in series: k = 1/sum(1/k_i)
    # a1 = ..., a2 = ..., k_sw = ..., a_sw = ...   (cubic_soft_windup)
    # k1, k2, k3 = ... (N m/rad), t1, t2 = ... (N m)  (three_slope, a catalogue's curve)

    [friction]                      # on the link side of the spring: f(q̇)
    model = "none"                  # or "tanh" (gamma = [6 values]), "viscous" (b),
                                    # "coulomb_viscous" or "stribeck" (their keys)

    [motor_friction]                # on the motor side: f_m(q̇_m), the same models
    model = "none"                  # (and "lugre", with its bristle states)

    [hysteresis]                    # optional: a stateful torque beside the spring
    model = "dahl"                  # stiffness (N m/rad), saturation (N m)

    [card]                          # optional: what an actuator card is and its source
    name = "..."                    # (text only: name, source, measured_from, notes)

Every table and key is checked: an unknown one (a typo) is refused with the known ones
and the closest match, a value that is not a number or has the wrong number of entries
is refused naming its key, and errors from a file name the file
(:class:`~fjmanip.errors.MotorConfigError`).
"""

from __future__ import annotations

import difflib
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import FjmanipError, MotorConfigError, RobotLoadError
from ..registry import Registry
from .friction import FRICTION_MODELS, FrictionModel
from .gearing import reflected, reflected_array
from .hysteresis import HYSTERESIS_MODELS
from .layer import MotorLayer
from .stiffness import STIFFNESS_MODELS, StiffnessModel

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["load_motor_layer_file", "motor_layer_from_dict"]


_TABLES = ("motor", "stiffness", "friction", "motor_friction", "hysteresis", "card")
_DRIVE_KEYS = ("damping", "backlash", "backlash_smoothing")
_MOTOR_KEYS = (
    "rotor_inertia", "coupling", "rotor_on_link_inertia", "joints", "gear_ratio", "side",
    *_DRIVE_KEYS,
)  # fmt: skip
_CARD_KEYS = ("name", "source", "measured_from", "notes")
#: How [motor] entries given motor-side scale with N (link = motor × N^exponent).
_MOTOR_SIDE_EXPONENTS = {"damping": 2, "backlash": -1, "backlash_smoothing": -1}


def _check_keys(source: str, table: str, keys: Any, known: tuple[str, ...]) -> None:
    for key in keys:
        if key not in known:
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            where = f"{table}.{key}" if table else f"[{key}]"
            known_text = f"{', '.join(known) or '(none)'}{hint}"
            raise MotorConfigError(source, where, key, known_text, unknown=True)


def _boolean(source: str, table: Mapping[str, Any], key: str) -> bool:
    """A TOML boolean entry: ``true`` or ``false`` only (``"false"`` is a string, not false)."""
    value = table.get(key, False)
    if not isinstance(value, bool):
        raise MotorConfigError(source, f"motor.{key}", value, "true or false (a TOML boolean, "
                               "unquoted)")  # fmt: skip
    return value


def _has_bool(value: Any) -> bool:
    """Whether a TOML value holds a boolean anywhere (``true`` is not the number 1)."""
    if isinstance(value, bool):
        return True
    return isinstance(value, list | tuple) and any(_has_bool(v) for v in value)


def _check_numbers(source: str, table: str, d: Mapping[str, Any], keys: Any, n: int) -> None:
    """Every listed entry is a number or a list of numbers of length n (gamma: 6 x n)."""
    for key in keys:
        if key in d and _has_bool(d[key]):
            raise MotorConfigError(
                source, f"{table}.{key}", d[key], "numbers, not true/false"
            )  # fmt: skip
        if key not in d:
            continue
        try:
            v = np.asarray(d[key], dtype=float)
        except (TypeError, ValueError):
            raise MotorConfigError(
                source, f"{table}.{key}", d[key], "a number or a list of numbers"
            ) from None
        if key == "gamma":  # its shape (6 x n) is the model's to check
            continue
        if v.ndim > 1 or (v.ndim == 1 and v.shape[0] != n):
            raise MotorConfigError(
                source, f"{table}.{key}", d[key],
                f"a scalar or {n} entries, one per joint (motor.rotor_inertia has {n})",
            )  # fmt: skip


def motor_layer_from_dict(
    cfg: Mapping[str, Any],
    stiffness_models: Registry[type[StiffnessModel]] = STIFFNESS_MODELS,
    friction_models: Registry[type[FrictionModel]] = FRICTION_MODELS,
    source: str = "motor layer",
) -> MotorLayer:
    """Build a :class:`MotorLayer` from a parsed TOML document.

    Parameters
    ----------
    cfg : mapping
        The document: ``[motor]``, ``[stiffness]``, ``[friction]`` tables (module
        docstring).
    stiffness_models, friction_models : Registry, optional
        The models known by name; extend them with ``Registry.with_entries`` to read
        a model of your own.
    source : str, optional
        Where the document came from, for error messages (the file's path).

    Raises
    ------
    MotorConfigError
        On an unknown table or key, a missing or non-numeric entry, or entries whose
        length differs from the number of rotor inertias.
    UnknownNameError
        On an unknown ``model`` name (the message names the source and the key).
    """
    _check_keys(source, "", cfg, _TABLES)
    for table in _TABLES:  # a table written as a plain value: named, not an AttributeError
        if table in cfg and not isinstance(cfg[table], Mapping):
            raise MotorConfigError(source, f"[{table}]", cfg[table],
                                   f"a table ([{table}] with its entries below it), not a "
                                   "plain value")  # fmt: skip
    motor = cfg.get("motor")
    if not isinstance(motor, Mapping) or "rotor_inertia" not in motor:
        raise MotorConfigError(source, "motor.rotor_inertia", None, "given in a [motor] table")
    _check_keys(source, "motor", motor, _MOTOR_KEYS)
    if _has_bool(motor["rotor_inertia"]):
        raise MotorConfigError(
            source, "motor.rotor_inertia", motor["rotor_inertia"], "numbers, not true/false"
        )
    try:
        jm = np.atleast_1d(np.asarray(motor["rotor_inertia"], float))
    except (TypeError, ValueError):
        raise MotorConfigError(
            source, "motor.rotor_inertia", motor["rotor_inertia"], "a number or a list of numbers"
        ) from None
    if jm.ndim != 1:
        raise MotorConfigError(source, "motor.rotor_inertia", motor["rotor_inertia"], "a list")
    if np.ndim(motor["rotor_inertia"]) == 0:  # a scalar: as many joints as the lists say
        lengths = {len(v) for t in _TABLES for d in [cfg.get(t)] if isinstance(d, Mapping)
                   for k, v in d.items() if isinstance(v, list) and k not in ("gamma", "series")
                   and not (t == "motor" and k == "joints")}  # fmt: skip
        if isinstance(motor.get("joints"), list):
            lengths.add(len(motor["joints"]))
        if len(lengths) == 1:
            jm = np.full(lengths.pop(), float(jm[0]))
        elif len(lengths) > 1:
            raise MotorConfigError(source, "per-joint entries", sorted(lengths),
                                   "lists of one length, one entry per joint (with a "
                                   "scalar motor.rotor_inertia they set the joints)")  # fmt: skip
    n = jm.shape[0]
    _check_numbers(source, "motor", motor, (*_DRIVE_KEYS, "gear_ratio"), n)
    side = motor.get("side", "link")
    if side not in ("link", "motor"):
        raise MotorConfigError(source, "motor.side", side, '"link" (default) or "motor"')
    card = cfg.get("card", {})
    if not isinstance(card, Mapping):
        raise MotorConfigError(source, "[card]", card, "a table")
    _check_keys(source, "card", card, _CARD_KEYS)
    st = dict(cfg.get("stiffness", {}))
    fr = cfg.get("friction", {"model": "none"})
    mf = cfg.get("motor_friction", {"model": "none"})
    hy = cfg.get("hysteresis")
    if "series" in st:  # massless linear stages in series: one linear spring
        _check_keys(source, "stiffness", st, ("model", "series"))
        if st.get("model", "linear") != "linear":
            raise MotorConfigError(source, "stiffness.series", st["series"], 'model = "linear"')
        st = {"model": "linear", "k": _series(source, st["series"], n)}
    stiffness_cls = stiffness_models.lookup(st.get("model", "linear"), f"{source}: stiffness.model")
    friction_cls = friction_models.lookup(fr.get("model", "none"), f"{source}: friction.model")
    motor_friction_cls = friction_models.lookup(
        mf.get("model", "none"), f"{source}: motor_friction.model"
    )
    tables: list[tuple[str, Mapping[str, Any], Any]] = [
        ("stiffness", st, stiffness_cls), ("friction", fr, friction_cls),
        ("motor_friction", mf, motor_friction_cls),
    ]  # fmt: skip
    hysteresis_cls = None
    if hy is not None:
        if not isinstance(hy, Mapping) or "model" not in hy:
            raise MotorConfigError(source, "hysteresis.model", None, 'given, e.g. "dahl"')
        hysteresis_cls = HYSTERESIS_MODELS.lookup(hy["model"], f"{source}: hysteresis.model")
        tables.append(("hysteresis", hy, hysteresis_cls))
    for table, d, cls in tables:
        if cls.toml_keys is not None:
            _check_keys(source, table, d, ("model", *cls.toml_keys))
            _check_numbers(source, table, d, cls.toml_keys, n)
    try:
        ratio = np.ones(n) if "gear_ratio" not in motor else _table_ratio(motor, n)
        stiffness = stiffness_cls.from_table(st, n)
        motor_friction = motor_friction_cls.from_table(mf, n)
        hysteresis = None if hysteresis_cls is None or hy is None else (
            hysteresis_cls.from_table(hy, n)
        )  # fmt: skip
        drive = {key: motor.get(key) for key in _DRIVE_KEYS}
        if side == "motor":  # datasheet values before the gear: reflect them
            jm = reflected_array(jm, ratio, 2)
            stiffness = reflected(stiffness, ratio)
            motor_friction = reflected(motor_friction, ratio)
            hysteresis = None if hysteresis is None else reflected(hysteresis, ratio)
            drive = {
                k: None if v is None else reflected_array(np.full(n, v) if np.ndim(v) == 0
                                                          else v, ratio, _MOTOR_SIDE_EXPONENTS[k])
                for k, v in drive.items()
            }  # fmt: skip
        return MotorLayer(
            jm,
            stiffness,
            friction_cls.from_table(fr, n),
            coupling=motor.get("coupling", "none"),
            motor_friction=motor_friction,
            rotor_on_link_inertia=_boolean(source, motor, "rotor_on_link_inertia"),
            source=source,
            hysteresis=hysteresis,
            gear_ratio=ratio,
            joints=motor.get("joints"),
            **drive,
        )
    except MotorConfigError:
        raise
    except FjmanipError as exc:
        name = getattr(exc, "name", "")
        table = "motor"
        for t, _, cls in tables:
            if name in (cls.toml_keys or ()):
                table = t
        why = getattr(exc, "requirement", str(exc))
        raise MotorConfigError(source, f"{table}.{name}", getattr(exc, "value", None), why) from exc


def _table_ratio(motor: Mapping[str, Any], n: int) -> np.ndarray:
    v = np.asarray(motor["gear_ratio"], float)
    return np.full(n, float(v)) if v.ndim == 0 else v


def _series(source: str, stages: Any, n: int) -> Any:
    """1 / Σ 1/k_i over the stages (a list of stage stiffnesses, each a scalar or n)."""
    try:
        ks = [np.broadcast_to(np.asarray(k, float), (n,)) for k in stages]
    except (TypeError, ValueError):
        raise MotorConfigError(
            source, "stiffness.series", stages, "a list of stage stiffnesses (N m/rad)"
        ) from None
    if not ks or any(np.any(~(k > 0)) or not np.all(np.isfinite(k)) for k in ks):
        raise MotorConfigError(
            source, "stiffness.series", stages, "one or more finite stiffnesses > 0 (N m/rad)"
        )
    return [float(v) for v in 1.0 / np.sum([1.0 / k for k in ks], axis=0)]


def load_motor_layer_file(path: str | Path) -> MotorLayer:
    """Read a :class:`MotorLayer` from one TOML file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (format in the module docstring).

    Raises
    ------
    RobotLoadError
        If the file does not exist.
    MotorConfigError
        If it is not valid TOML or has a wrong, missing or unknown entry (the message
        names the file and the entry).
    """
    p = Path(path)
    if not p.is_file():
        raise RobotLoadError(str(p), "no such motor-parameter file")
    try:
        text = p.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MotorConfigError(str(p), "(file)", f"byte {exc.start}", "UTF-8 text (TOML)") from None
    except OSError as exc:
        raise MotorConfigError(str(p), "(file)", str(p), f"a readable file "
                               f"({exc.strerror or exc})") from None  # fmt: skip
    try:
        cfg = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MotorConfigError(str(p), "(file)", "TOML", f"valid TOML ({exc})") from exc
    return motor_layer_from_dict(cfg, source=str(p))
