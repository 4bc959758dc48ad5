"""The optional compiled RK4 stepper: the plant's step in C++ against Pinocchio's ABA.

The extension ``fjmanip.steppers._core`` is built at install time from
``fjmanip/steppers/_native/`` (``plant.hpp``, ``loop.hpp`` and the nanobind bindings of
``module.cpp``) when a C++ compiler is present (the build is optional: without one,
fjmanip installs and runs on the NumPy stepper alone). It compiles Pinocchio's
header-only ABA against a copy of the arm's Pinocchio model rebuilt from arrays, so it
shares no binary interface with the ``pinocchio`` Python bindings. Its interface is typed:
every array is checked for dtype, contiguity and shape at the boundary, and a wrong one is
a :class:`~fjmanip.errors.DimensionError` naming the argument, never a crash.

:class:`NativeStepper` has the interface of :class:`~fjmanip.steppers.rk4.RK4Stepper` and
computes the same method (identical stages and weights): the two agree to rounding.

What it covers: :data:`NATIVE_PLANTS` (the plant class of each coupling mode, with its
code in ``plant.hpp``), and the drive models of :data:`NATIVE_STIFFNESS` and
:data:`NATIVE_FRICTION` — read off the models' registries, each entry a built-in model
that declares its compiled form (:class:`~fjmanip.motor.compiled_form.CompiledForm`: its
function's name in ``drive.hpp`` and its parameter table). A plant with any other class
or model runs on the NumPy stepper, which calls the model's own ``torque``.
"""

from __future__ import annotations

import functools
import importlib.util
import sys
import warnings
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._checks import c_float64 as _c
from ..errors import CompiledModuleWarning, OptionalDependencyError, ParameterError
from ..motor.friction import FRICTION_MODELS, FrictionModel
from ..motor.hysteresis import HYSTERESIS_MODELS
from ..motor.stateful import StatefulElement
from ..motor.stiffness import STIFFNESS_MODELS, StiffnessModel
from ..plant.base import FlexibleJointPlant
from ..plant.constant import ConstantCouplingPlant
from ..plant.reduced import ReducedPlant
from ..plant.rotor_bodies import RotorBodyPlant
from ..robot.link_model import SUPPORTED_JOINTS
from .base import Stepper

__all__ = [
    "NATIVE_FRICTION",
    "NATIVE_PLANTS",
    "NATIVE_STATEFUL",
    "NATIVE_STIFFNESS",
    "NativeStepper",
    "drive_arguments",
    "drive_unsupported_reason",
    "load_module",
    "model_arrays",
    "native_available",
    "native_floating_plant",
    "native_ideal_states",
    "native_module",
    "native_tree",
    "native_unsupported_reason",
]

_MODULE = "fjmanip.steppers._core"
_ABI = 21
# the joint-type codes of make_joint() in plant.hpp: RX, RY, RZ, revolute unaligned,
# PX, PY, PZ, prismatic unaligned, the order of link_model.SUPPORTED_JOINTS
_JOINT_CODES = {name: code for code, name in enumerate(SUPPORTED_JOINTS)}
_JOINT_CODES["JointModelFreeFlyer"] = len(SUPPORTED_JOINTS)  # a free-floating base (8)
#: Plant classes the compiled code implements, with the coupling code of plant.hpp.
NATIVE_PLANTS: Mapping[type[FlexibleJointPlant], int] = MappingProxyType(
    {ReducedPlant: 0, ConstantCouplingPlant: 1, RotorBodyPlant: 2}
)


def _forms(*registries: Any, stateful: bool = False) -> Mapping[type, str]:
    return MappingProxyType(
        {
            cls: cls.native_name
            for registry in registries
            for cls in map(registry.__getitem__, registry)
            if getattr(cls, "native_name", None) and issubclass(cls, StatefulElement) == stateful
        }
    )


#: Built-in stiffness models with a compiled form, and its name in ``drive.hpp``.
NATIVE_STIFFNESS: Mapping[type[StiffnessModel], str] = _forms(STIFFNESS_MODELS)
#: Built-in friction models with a compiled form, and its name in ``drive.hpp``.
NATIVE_FRICTION: Mapping[type[FrictionModel], str] = _forms(FRICTION_MODELS)
#: Built-in stateful elements (LuGre, hysteresis) with a compiled form in ``drive.hpp``.
NATIVE_STATEFUL: Mapping[type, str] = _forms(FRICTION_MODELS, HYSTERESIS_MODELS, stateful=True)
#: The side codes of drive.hpp's Internal: link friction, motor friction, hysteresis.
_SIDES = {"friction": 0, "motor_friction": 1, "hysteresis": 2}


@functools.lru_cache(maxsize=1)
def _library() -> Any | None:
    """The compiled module next to this one, or ``None`` when it was not built.

    A module that is there but cannot be imported (a broken or foreign build, another
    interface version) warns with :class:`CompiledModuleWarning` and counts as absent:
    the NumPy stepper and the Python engine run instead.
    """
    try:
        spec = importlib.util.find_spec(_MODULE)
    except (ImportError, ValueError):
        spec = None
    if spec is None or spec.origin is None:
        return None
    return load_module(Path(spec.origin))


def load_module(path: Path) -> Any | None:
    """Import and check the compiled module at ``path``; ``None`` (with a warning) if unusable.

    Parameters
    ----------
    path : pathlib.Path
        The extension module's file.
    """
    try:
        mod = sys.modules.get(_MODULE)
        if mod is None or getattr(mod, "__file__", None) != str(path):
            spec = importlib.util.spec_from_file_location(_MODULE, path)
            if spec is None or spec.loader is None:
                raise ImportError("not an extension module")
            mod = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(mod)
        abi = getattr(mod, "ABI", None)
        if abi != _ABI:
            raise ImportError(f"interface version {abi}, expected {_ABI}")
    except ImportError as exc:
        warnings.warn(
            f"the compiled module {path} cannot be used ({exc}); running on the NumPy "
            "stepper and the Python engine. Reinstall fjmanip (pip install -e .) to rebuild it",
            CompiledModuleWarning,
            stacklevel=3,
        )
        return None
    return mod


def native_module() -> Any | None:
    """The compiled module (for the compiled loop), or ``None`` when it was not built."""
    return _library()


def native_ideal_states(
    Phi: NDArray[np.float64],
    Gamma: NDArray[np.float64],
    C: NDArray[np.float64],
    x0: NDArray[np.float64],
    U: Any,
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """x_m[k+1] = Φ x_m[k] + Γ u_m[k] from x0 over the rows of U, and y_m = C_m x_m, compiled.

    ``None`` when the library was not built.

    Parameters
    ----------
    Phi, Gamma, C : numpy.ndarray
        The discretised ideal model and its output matrix, shapes (n_m, n_m), (n_m, p_m)
        and (m, n_m).
    x0 : numpy.ndarray
        Initial state, shape (n_m,).
    U : array_like
        Held inputs, shape (N, p_m).

    Returns
    -------
    tuple of numpy.ndarray or None
        The states, shape (N, n_m), and outputs, shape (N, m).
    """
    lib = _library()
    if lib is None:
        return None
    X, Y = lib.ideal_states(*(np.ascontiguousarray(a, float) for a in (Phi, Gamma, C, x0, U)))
    return np.asarray(X), np.asarray(Y)


def native_available() -> bool:
    """Whether the compiled stepper was built with this installation."""
    return _library() is not None


def native_unsupported_reason(plant: FlexibleJointPlant) -> str | None:
    """Why the compiled stepper cannot run ``plant`` (``None`` when it can).

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant to integrate.
    """
    if _library() is None:
        return "the compiled extension was not built with this installation"
    reason = plant.base.stepper_reason(NativeStepper.backend)
    if reason is not None:
        return reason
    if type(plant) not in NATIVE_PLANTS:
        return f"plant class {type(plant).__name__} is not built in"
    return drive_unsupported_reason(plant)


def drive_unsupported_reason(plant: FlexibleJointPlant) -> str | None:
    """Why the compiled code cannot run the plant's stiffness or friction model, or None.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant (fixed or free base).
    """
    lib = _library()
    for side, element in plant.motor.stateful_elements():
        name = NATIVE_STATEFUL.get(type(element))
        if name is None:
            return (
                f"{side} model {type(element).__name__} has internal states and no compiled "
                "form (a built-in's exact type runs compiled)"
            )
        if lib is not None and name not in _codes(lib, "stateful"):
            return f"{side} model {type(element).__name__}: no form {name!r} in this build"
    stateful = {side for side, _ in plant.motor.stateful_elements()}
    stiff, fric, mfric = plant.motor.stiffness, plant.motor.friction, plant.motor.motor_friction
    for family, model, name, side in (
        ("stiffness", stiff, NATIVE_STIFFNESS.get(type(stiff)), "stiffness"),
        ("friction", fric, NATIVE_FRICTION.get(type(fric)), "friction"),
        ("friction", mfric, NATIVE_FRICTION.get(type(mfric)), "motor_friction"),
    ):
        if side in stateful:
            continue
        if name is None:
            return f"{family} model {type(model).__name__} is not built in"
        if lib is not None and name not in _codes(lib, family):
            return f"{family} model {type(model).__name__}: no form {name!r} in this build"
    return None


@functools.lru_cache(maxsize=4)
def _codes(lib: Any, family: str) -> Mapping[str, tuple[int, int]]:
    """{form name: (code, parameter rows)} of the compiled build's ``drive.hpp`` tables."""
    forms = {"stiffness": lib.stiffness_forms, "friction": lib.friction_forms,
             "stateful": lib.stateful_forms}[family]()  # fmt: skip
    return MappingProxyType({name: (code, rows) for code, (name, rows) in enumerate(forms)})


def model_arrays(model: pin.Model) -> list[NDArray[np.generic]]:
    """Parents, joint codes, axes, placements, inertias and gravity of a Pinocchio model."""
    nj = model.njoints - 1
    parents = np.array([model.parents[j] for j in range(1, nj + 1)], dtype=np.int32)
    codes = np.empty(nj, dtype=np.int32)
    axes = np.zeros((nj, 3))
    placements = np.empty((nj, 12))
    inertias = np.empty((nj, 13))
    for j in range(1, nj + 1):
        jm = model.joints[j]
        name = jm.shortname()
        if name not in _JOINT_CODES:
            raise ParameterError("joint type", name, f"one of {', '.join(_JOINT_CODES)}")
        if name == "JointModelFreeFlyer" and j != 1:
            raise ParameterError("joint type", name, "a free flyer only as the root joint")
        codes[j - 1] = _JOINT_CODES[name]
        if name.endswith("Unaligned"):
            axes[j - 1] = np.asarray(jm.extract().axis)
        M = model.jointPlacements[j]
        placements[j - 1, :9] = np.asarray(M.rotation).ravel()
        placements[j - 1, 9:] = np.asarray(M.translation)
        Y = model.inertias[j]
        inertias[j - 1, 0] = Y.mass
        inertias[j - 1, 1:4] = np.asarray(Y.lever)
        inertias[j - 1, 4:] = np.asarray(Y.inertia).ravel()
    gravity = np.array(model.gravity.linear, dtype=float)
    return [parents, codes, axes, placements, inertias, gravity]


def native_tree(model: pin.Model) -> Any:
    """The compiled copy of a Pinocchio model (``_core.Tree``); the module must be built.

    Parameters
    ----------
    model : pinocchio.Model
        A tree of single-axis joints (:data:`fjmanip.robot.link_model.SUPPORTED_JOINTS`).
    """
    lib = _library()
    if lib is None:
        raise OptionalDependencyError(
            "the compiled core (fjmanip.steppers._core)",
            None,
            "reinstall fjmanip with a C++ compiler on the PATH",
        )
    return lib.tree(*model_arrays(model))


def drive_arguments(plant: FlexibleJointPlant) -> dict[str, Any]:
    """The drive's compiled form, as the compiled plants' keyword arguments.

    Rotor inertias (their inverses), each friction and stiffness model's form code and
    (rows, n) table, the transmission damping (n), the backlash's [b; ε] (2, n), and the
    stateful elements' (form code, side) pairs (k, 2) with their tables stacked (rows, n).

    Parameters
    ----------
    plant : FlexibleJointPlant
        A plant of built-in drive models (:func:`drive_unsupported_reason`).
    """
    lib = _library()
    assert lib is not None
    n, motor = plant.n, plant.motor
    stiff, fric, mfric = motor.stiffness, motor.friction, motor.motor_friction
    friction_codes, stateful_codes = _codes(lib, "friction"), _codes(lib, "stateful")
    elements = motor.stateful_elements()
    sides = {side for side, _ in elements}
    none = (friction_codes["none"][0], np.zeros((0, n)))

    def friction(side: str, model: FrictionModel) -> tuple[int, NDArray[np.float64]]:
        if side in sides:  # run as a stateful element instead
            return none
        return friction_codes[NATIVE_FRICTION[type(model)]][0], model.native_parameters(n)

    fk, fp = friction("friction", fric)
    mk, mp = friction("motor_friction", mfric)
    codes = [(stateful_codes[NATIVE_STATEFUL[type(e)]][0], _SIDES[side]) for side, e in elements]
    tables = [e.native_parameters(n) for _, e in elements]  # type: ignore[attr-defined]
    return {
        "inv_jm": _c(1.0 / np.asarray(motor.rotor_inertia, float)),
        "stiffness_kind": _codes(lib, "stiffness")[NATIVE_STIFFNESS[type(stiff)]][0],
        "stiffness": _c(stiff.native_parameters(n)),
        "friction_kind": fk,
        "friction": _c(fp),
        "damping": _c(motor.damping),
        "backlash": _c(np.stack([motor.backlash, motor.backlash_smoothing])),
        "motor_friction_kind": mk,
        "motor_friction": _c(mp),
        "internal_codes": np.ascontiguousarray(np.array(codes, np.int32).reshape(-1, 2)),
        "internal": _c(np.concatenate(tables) if tables else np.zeros((0, n))),
    }


def native_floating_plant(plant: Any, dt: float, substeps: int, tree: Any = None) -> Any:
    """The compiled free-floating plant (``_core.Plant``, RKMK4) of a ``FreeFloatingPlant``.

    Parameters
    ----------
    plant : FreeFloatingPlant
        The plant; built-in stiffness and friction models.
    dt : float
        Control period, s.
    substeps : int
        RKMK4 steps per period.
    tree : _core.Tree, optional
        Its compiled tree, when the caller has it already.
    """
    lib = _library()
    if lib is None:
        raise OptionalDependencyError(
            "the compiled core (fjmanip.steppers._core)",
            None,
            "reinstall fjmanip with a C++ compiler on the PATH, or use backend='lie'",
        )
    reason = drive_unsupported_reason(plant)
    if reason is not None:
        raise ParameterError("plant", plant.name, f"built-in stiffness and friction ({reason})")
    t = plant.tree

    def i32(a: Any) -> NDArray[np.int32]:
        return np.ascontiguousarray(a, dtype=np.int32)

    return lib.floating_plant(
        native_tree(plant.solver_model()) if tree is None else tree, n=plant.n,
        rotor_bodies=bool(t.rotor_v.size), link_q=i32(t.link_q), link_v=i32(t.link_v),
        rotor_q=i32(t.rotor_q), rotor_v=i32(t.rotor_v), **drive_arguments(plant),
        h=dt / substeps, substeps=substeps,
    )  # fmt: skip


class NativeStepper(Stepper):
    """Classical RK4 for the plant in compiled code; the interface of ``RK4Stepper``.

    Parameters
    ----------
    plant : FlexibleJointPlant
        The plant; its stiffness and friction must be built-in models
        (:func:`native_unsupported_reason`).
    dt : float
        Control period, s.
    substeps : int
        RK4 steps per period.

    Raises
    ------
    OptionalDependencyError
        If the extension was not built with this installation.
    ParameterError
        If the plant uses a model the compiled code does not implement.
    """

    backend = "native"

    @classmethod
    def unsupported_reason(cls, plant: FlexibleJointPlant) -> str | None:
        """:func:`native_unsupported_reason`.

        Parameters
        ----------
        plant : FlexibleJointPlant
            The plant to integrate.
        """
        return native_unsupported_reason(plant)

    def __init__(self, plant: FlexibleJointPlant, dt: float, substeps: int) -> None:
        lib = _library()
        if lib is None:
            raise OptionalDependencyError(
                "the compiled stepper (fjmanip.steppers._core)",
                None,
                "it is built when fjmanip is installed with a C++ compiler on the PATH "
                "(reinstall, e.g. pip install -e .), or use backend='numpy'",
            )
        reason = native_unsupported_reason(plant)
        if reason is not None:
            raise ParameterError("backend", "native", f"a plant of built-in models ({reason})")
        super().__init__(plant, dt, substeps)
        n = plant.n
        li, ri = plant.rotor_indices()
        self._plant = lib.plant(
            native_tree(plant.solver_model()), n=n, coupling=NATIVE_PLANTS[type(plant)],
            link_index=np.ascontiguousarray(li, dtype=np.int32),
            rotor_index=np.ascontiguousarray(ri, dtype=np.int32),
            S=np.ascontiguousarray(plant.coupling_matrix, dtype=float),
            **drive_arguments(plant), h=self.h, substeps=self.substeps,
        )  # fmt: skip

    @property
    def handle(self) -> Any:
        """The compiled plant (``_core.Plant``), for the compiled loop."""
        return self._plant

    def step(self, z: NDArray[np.float64], tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """Advance z = [q, q_m, q̇, q̇_m] by one period with τ held; new array."""
        return np.asarray(self._plant.step(_c(z), _c(tau)))

    def step_many(
        self, z: NDArray[np.float64], tau: NDArray[np.float64], count: int
    ) -> NDArray[np.float64]:
        """``count`` periods with τ held, in one compiled call (the stepper's own cost).

        Parameters
        ----------
        z : numpy.ndarray
            State [q, q_m, q̇, q̇_m], shape (4n,).
        tau : numpy.ndarray
            Held torque, shape (n,), N·m.
        count : int
            Periods.
        """
        return np.asarray(self._plant.step_many(_c(z), _c(tau), int(count)))

    def accelerations(
        self, z: NDArray[np.float64], tau: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """[q̈; q̈_m] (shape (2n,), rad/s²) at z = [q, q_m, q̇, q̇_m], from the compiled code."""
        return np.asarray(self._plant.accelerations(_c(z), _c(tau)))
