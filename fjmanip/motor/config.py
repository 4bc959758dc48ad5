"""Reading motor-layer parameters from TOML.

Format (every array has one entry per joint; a scalar is repeated)::

    [motor]
    rotor_inertia = [1.0, 1.0]      # J_m, kg m^2
    coupling = "none"               # "none" | "constant" | "rotor_bodies"
    rotor_on_link_inertia = false   # with coupling = "constant" only
    damping = 0.0                   # transmission damping d, N m s/rad (optional)
    backlash = 0.0                  # dead-zone half-width b, rad (optional)
    backlash_smoothing = 0.0        # its smoothing width, rad; 0: exact (optional)

    [stiffness]
    model = "linear"                # or "cubic_soft_windup"
    k = [500.0, 500.0]              # N m/rad  (linear)
    # a1 = ..., a2 = ..., k_sw = ..., a_sw = ...   (cubic_soft_windup)

    [friction]                      # on the link side of the spring: f(q̇)
    model = "none"                  # or "tanh" (gamma = [6 values]), "viscous" (b),
                                    # "coulomb_viscous" or "stribeck" (their keys)

    [motor_friction]                # on the motor side: f_m(q̇_m), the same models
    model = "none"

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
from .layer import MotorLayer
from .stiffness import STIFFNESS_MODELS, StiffnessModel

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["load_motor_layer", "motor_layer_from_dict"]


_TABLES = ("motor", "stiffness", "friction", "motor_friction")
_DRIVE_KEYS = ("damping", "backlash", "backlash_smoothing")
_MOTOR_KEYS = ("rotor_inertia", "coupling", "rotor_on_link_inertia", "joints", *_DRIVE_KEYS)


def _check_keys(source: str, table: str, keys: Any, known: tuple[str, ...]) -> None:
    for key in keys:
        if key not in known:
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            where = f"{table}.{key}" if table else f"[{key}]"
            known_text = f"{', '.join(known) or '(none)'}{hint}"
            raise MotorConfigError(source, where, key, known_text, unknown=True)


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
        if key not in d or key == "gamma":
            continue
        try:
            v = np.asarray(d[key], dtype=float)
        except (TypeError, ValueError):
            raise MotorConfigError(
                source, f"{table}.{key}", d[key], "a number or a list of numbers"
            ) from None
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
    n = jm.shape[0]
    _check_numbers(source, "motor", motor, _DRIVE_KEYS, n)
    st = cfg.get("stiffness", {})
    fr = cfg.get("friction", {"model": "none"})
    mf = cfg.get("motor_friction", {"model": "none"})
    stiffness_cls = stiffness_models.lookup(st.get("model", "linear"), f"{source}: stiffness.model")
    friction_cls = friction_models.lookup(fr.get("model", "none"), f"{source}: friction.model")
    motor_friction_cls = friction_models.lookup(
        mf.get("model", "none"), f"{source}: motor_friction.model"
    )
    for table, d, cls in (("stiffness", st, stiffness_cls), ("friction", fr, friction_cls),
                          ("motor_friction", mf, motor_friction_cls)):  # fmt: skip
        if cls.toml_keys is not None:
            _check_keys(source, table, d, ("model", *cls.toml_keys))
            _check_numbers(source, table, d, cls.toml_keys, n)
    try:
        return MotorLayer(
            jm,
            stiffness_cls.from_table(st, n),
            friction_cls.from_table(fr, n),
            coupling=motor.get("coupling", "none"),
            motor_friction=motor_friction_cls.from_table(mf, n),
            rotor_on_link_inertia=bool(motor.get("rotor_on_link_inertia", False)),
            source=source,
            **{key: motor.get(key) for key in _DRIVE_KEYS},
        )
    except MotorConfigError:
        raise
    except FjmanipError as exc:
        name = getattr(exc, "name", "")
        table = "motor"
        for t, cls in (("stiffness", stiffness_cls), ("friction", friction_cls),
                       ("motor_friction", motor_friction_cls)):  # fmt: skip
            if name in (cls.toml_keys or ()):
                table = t
        why = getattr(exc, "requirement", str(exc))
        raise MotorConfigError(source, f"{table}.{name}", getattr(exc, "value", None), why) from exc


def load_motor_layer(path: str | Path) -> MotorLayer:
    """Read a :class:`MotorLayer` from a TOML file.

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
        cfg = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise MotorConfigError(str(p), "(file)", "TOML", f"valid TOML ({exc})") from exc
    return motor_layer_from_dict(cfg, source=str(p))
