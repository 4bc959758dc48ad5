"""Reading motor-layer parameters from TOML.

Format (every array has one entry per joint; a scalar is repeated)::

    [motor]
    rotor_inertia = [1.0, 1.0]      # J_m, kg m^2
    coupling = "none"               # "none" | "constant" | "rotor_bodies"
    rotor_on_link_inertia = false   # with coupling = "constant" only

    [stiffness]
    model = "linear"                # or "cubic_soft_windup"
    k = [500.0, 500.0]              # N m/rad  (linear)
    # a1 = ..., a2 = ..., k_sw = ..., a_sw = ...   (cubic_soft_windup)

    [friction]
    model = "none"                  # or "tanh" (gamma = [6 values]) or "viscous" (b)
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError, RobotLoadError
from ..registry import Registry
from .friction import FRICTION_MODELS, FrictionModel
from .layer import MotorLayer
from .stiffness import STIFFNESS_MODELS, StiffnessModel

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["load_motor_layer", "motor_layer_from_dict"]


def motor_layer_from_dict(
    cfg: Mapping[str, Any],
    stiffness_models: Registry[type[StiffnessModel]] = STIFFNESS_MODELS,
    friction_models: Registry[type[FrictionModel]] = FRICTION_MODELS,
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
    """
    motor = cfg.get("motor")
    if not isinstance(motor, Mapping) or "rotor_inertia" not in motor:
        raise ParameterError("motor.rotor_inertia", None, "given in a [motor] table")
    jm = np.atleast_1d(np.asarray(motor["rotor_inertia"], float))
    n = jm.shape[0]
    st = cfg.get("stiffness", {})
    stiffness_cls = stiffness_models.lookup(st.get("model", "linear"), "stiffness.model")
    fr = cfg.get("friction", {"model": "none"})
    friction_cls = friction_models.lookup(fr.get("model", "none"), "friction.model")
    return MotorLayer(
        jm,
        stiffness_cls.from_table(st, n),
        friction_cls.from_table(fr, n),
        coupling=motor.get("coupling", "none"),
        rotor_on_link_inertia=bool(motor.get("rotor_on_link_inertia", False)),
    )


def load_motor_layer(path: str | Path) -> MotorLayer:
    """Read a :class:`MotorLayer` from a TOML file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (format in the module docstring).
    """
    p = Path(path)
    if not p.is_file():
        raise RobotLoadError(str(p), "no such motor-parameter file")
    try:
        cfg = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(str(p), "TOML", f"valid TOML ({exc})") from exc
    return motor_layer_from_dict(cfg)
