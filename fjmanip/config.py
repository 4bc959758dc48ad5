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
from collections.abc import Callable, Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from .errors import ParameterError, RobotLoadError
from .friction import FrictionModel, NoFriction, TanhFriction, ViscousFriction
from .motor import MotorLayer
from .stiffness import CubicSoftWindupStiffness, LinearStiffness, StiffnessModel

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["FRICTION_MODELS", "STIFFNESS_MODELS", "load_motor_layer", "motor_layer_from_dict"]


def _vec(d: Mapping[str, Any], key: str, n: int) -> np.ndarray:
    if key not in d:
        raise ParameterError(key, None, "given in the TOML table")
    v = np.asarray(d[key], dtype=float)
    return np.full(n, float(v)) if v.ndim == 0 else v


#: Stiffness model constructors by TOML name.
STIFFNESS_MODELS: Mapping[str, Callable[[Mapping[str, Any], int], StiffnessModel]] = (
    MappingProxyType(
        {
            "linear": lambda d, n: LinearStiffness(_vec(d, "k", n)),
            "cubic_soft_windup": lambda d, n: CubicSoftWindupStiffness(
                _vec(d, "a1", n), _vec(d, "a2", n), _vec(d, "k_sw", n), float(d.get("a_sw", np.nan))
            ),
        }
    )
)

#: Friction model constructors by TOML name.
FRICTION_MODELS: Mapping[str, Callable[[Mapping[str, Any], int], FrictionModel]] = MappingProxyType(
    {
        "none": lambda d, n: NoFriction(),
        "tanh": lambda d, n: TanhFriction(np.asarray(d.get("gamma", []), float)),
        "viscous": lambda d, n: ViscousFriction(_vec(d, "b", n)),
    }
)


def motor_layer_from_dict(cfg: Mapping[str, Any]) -> MotorLayer:
    """Build a :class:`MotorLayer` from a parsed TOML document.

    Parameters
    ----------
    cfg : mapping
        The document: ``[motor]``, ``[stiffness]``, ``[friction]`` tables (module
        docstring).
    """
    motor = cfg.get("motor")
    if not isinstance(motor, Mapping) or "rotor_inertia" not in motor:
        raise ParameterError("motor.rotor_inertia", None, "given in a [motor] table")
    jm = np.atleast_1d(np.asarray(motor["rotor_inertia"], float))
    n = jm.shape[0]
    st = cfg.get("stiffness", {})
    st_name = st.get("model", "linear")
    if st_name not in STIFFNESS_MODELS:
        raise ParameterError("stiffness.model", st_name, f"one of {sorted(STIFFNESS_MODELS)}")
    fr = cfg.get("friction", {"model": "none"})
    fr_name = fr.get("model", "none")
    if fr_name not in FRICTION_MODELS:
        raise ParameterError("friction.model", fr_name, f"one of {sorted(FRICTION_MODELS)}")
    return MotorLayer(
        jm,
        STIFFNESS_MODELS[st_name](st, n),
        FRICTION_MODELS[fr_name](fr, n),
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
