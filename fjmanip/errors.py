"""Exception and warning hierarchy of fjmanip.

Every error raised on purpose by fjmanip derives from :class:`FjmanipError`. Each
specific subclass also derives from the matching built-in exception, so callers can
catch either ``fjmanip.FjmanipError`` or the standard ``ValueError``/``KeyError``/...,
and each carries the data that caused it as attributes. Every warning derives from
:class:`FjmanipWarning` (a ``UserWarning``).
"""

from __future__ import annotations

import functools
from typing import Any

__all__ = [
    "ClusterError",
    "CompiledModuleWarning",
    "ControllerError",
    "DimensionError",
    "FjmanipError",
    "FjmanipWarning",
    "FrameNotFoundError",
    "InertiaWarning",
    "JointLimitWarning",
    "JointNotFoundError",
    "MemoryLimitError",
    "ModelCouplingWarning",
    "MotorConfigError",
    "NonFiniteInputError",
    "OptionalDependencyError",
    "OutputPathError",
    "ParameterError",
    "PathError",
    "ResultFileError",
    "RobotLoadError",
    "RunStoreError",
    "SamplingWarning",
    "SignalNotFoundError",
    "SimulationDiverged",
    "SingularityWarning",
    "UnknownNameError",
    "UnsupportedJointError",
    "WorkspaceError",
]


class FjmanipError(Exception):
    """Root of all fjmanip errors.

    Every fjmanip error pickles with the arguments it was made with and the data it
    carries, so one raised in a worker process (a campaign's, a Dask cluster's) reaches the
    parent as itself, not as a broken pool.
    """

    _made_with: tuple[tuple[Any, ...], dict[str, Any]]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Make each subclass's ``__init__`` keep its arguments (for :meth:`__reduce__`)."""
        super().__init_subclass__(**kwargs)
        init = cls.__dict__.get("__init__")
        if init is None:
            return

        @functools.wraps(init)
        def keeping(self: FjmanipError, *args: Any, **kw: Any) -> None:
            if "_made_with" not in self.__dict__:  # the most derived class's arguments
                self._made_with = (args, kw)
            init(self, *args, **kw)

        cls.__init__ = keeping  # type: ignore[method-assign,assignment]

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the constructor's arguments and the instance's attributes.

        A value that does not pickle (a lambda, an open file) travels as its repr, so the
        error still reaches the parent process with its message.
        """
        args, kwargs = self.__dict__.get("_made_with", (self.args, {}))
        state = {k: v for k, v in self.__dict__.items() if k != "_made_with"}
        args = tuple(_picklable(a) for a in args)
        kwargs = {k: _picklable(v) for k, v in kwargs.items()}
        state = {k: _picklable(v) for k, v in state.items()}
        return (_remake, (type(self), args, kwargs, state))


def _picklable(value: Any) -> Any:
    """The value, or its repr where it does not pickle."""
    import pickle

    try:
        pickle.dumps(value)
    except Exception:  # any failure to pickle: the repr carries the message's content
        return repr(value)
    return value


def _remake(
    cls: type[FjmanipError], args: tuple[Any, ...], kwargs: dict[str, Any], state: dict[str, Any]
) -> FjmanipError:
    """An fjmanip error made again from its arguments, with its attributes (unpickling)."""
    err = cls(*args, **kwargs)
    err.__dict__.update(state)
    return err


class RobotLoadError(FjmanipError, OSError):
    """A robot description could not be found or parsed.

    Attributes
    ----------
    source : str
        The path or robot name that was asked for.
    reason : str
        What went wrong.
    """

    def __init__(self, source: str, reason: str) -> None:
        self.source = str(source)
        self.reason = reason
        super().__init__(f"cannot load robot {self.source!r}: {reason}")


class ResultFileError(FjmanipError, OSError):
    """A saved result is missing or unreadable.

    Attributes
    ----------
    path : str
        The file asked for.
    reason : str
        What is wrong with it.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = str(path)
        self.reason = reason
        super().__init__(f"cannot read result {self.path!r}: {reason}")


class RunStoreError(ResultFileError):
    """A campaign's run store (``runs.sqlite``) cannot be used: not one, corrupted, newer.

    Attributes
    ----------
    path : str
        The store's file.
    reason : str
        What is wrong with it.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = str(path)
        self.reason = reason
        OSError.__init__(self, f"cannot use the run store {self.path!r}: {reason}")


class _NameNotFoundError(FjmanipError, KeyError):
    """A named item is missing from the robot model (shared by frames and joints)."""

    kind = "item"

    def __init__(self, name: str, available: list[str]) -> None:
        self.name = name
        self.available = list(available)
        super().__init__(name)

    def __str__(self) -> str:
        return (
            f"{self.kind} {self.name!r} not found in the robot model; available "
            f"{self.kind}s: {', '.join(self.available)}"
        )


class SignalNotFoundError(_NameNotFoundError):
    """A result has no signal (or controller log) of that name.

    Attributes
    ----------
    name : str
        The signal that was asked for.
    available : list of str
        The signals the result has.
    """

    kind = "signal"

    def __str__(self) -> str:
        return f"the result has no signal {self.name!r}; it has: {', '.join(self.available)}"


class FrameNotFoundError(_NameNotFoundError):
    """A named frame does not exist in the robot model.

    Attributes
    ----------
    name : str
        The frame that was asked for.
    available : list of str
        The frames the model has.
    """

    kind = "frame"

    def __str__(self) -> str:
        return (
            f"frame {self.name!r} not found in the robot model (an --end-effector or --chain "
            f"frame; end_effector= or chain= in Python); 'fjmanip robots ROBOT' lists the "
            f"chains, and the frames are: {', '.join(self.available)}"
        )


class JointNotFoundError(_NameNotFoundError):
    """A named joint does not exist in the robot model.

    Attributes
    ----------
    name : str
        The joint that was asked for.
    available : list of str
        The joints the model has.
    """

    kind = "joint"

    def __init__(self, name: str, available: list[str], option: str | None = None) -> None:
        super().__init__(name, available)
        self.option = option

    def __str__(self) -> str:
        where = f" (given to --{self.option} / {self.option}=)" if self.option else ""
        return (
            f"joint {self.name!r}{where} matches no joint of the robot model; its joints: "
            f"{', '.join(self.available)}"
        )


class UnsupportedJointError(FjmanipError, ValueError):
    """A joint type that fjmanip cannot actuate through a flexible joint.

    Attributes
    ----------
    joint : str
        Name of the offending joint.
    joint_type : str
        Pinocchio's short name of its type.
    supported : tuple of str
        The joint types fjmanip supports.
    """

    def __init__(self, joint: str, joint_type: str, supported: tuple[str, ...]) -> None:
        self.joint = joint
        self.joint_type = joint_type
        self.supported = supported
        super().__init__(
            f"joint {joint!r} has unsupported type {joint_type}; fjmanip supports single-axis "
            f"joints with one configuration coordinate: {', '.join(supported)}. Lock it "
            f"(--lock {joint} or --keep/--chain without it; lock= or keep= in Python) or "
            f"change its type in the URDF "
            f"(continuous joints are supported; floating, planar and spherical ones are not)."
        )


class ParameterError(FjmanipError, ValueError):
    """A physical or control parameter is out of its valid range.

    Attributes
    ----------
    name : str
        The parameter's name.
    value : Any
        The offending value.
    requirement : str
        What the value must satisfy.
    """

    def __init__(self, name: str, value: Any, requirement: str) -> None:
        self.name = name
        self.value = value
        self.requirement = requirement
        super().__init__(f"parameter {name!r} = {value!r} is invalid: it must be {requirement}")


class UnknownNameError(ParameterError, KeyError):
    """A name that a family's registry does not know (a model, mode, stepper, engine).

    Attributes
    ----------
    kind : str
        The family (e.g. ``"stiffness model"``); also in ``name``.
    value : str
        The name asked for.
    known : tuple of str
        The names the registry has.
    """

    def __init__(self, kind: str, name: str, known: tuple[str, ...]) -> None:
        self.kind = kind
        self.known = tuple(known)
        super().__init__(kind, name, f"one of {', '.join(map(repr, self.known))}")

    def __str__(self) -> str:
        return f"unknown {self.kind} {self.value!r}; known: {', '.join(self.known)}"


class DimensionError(FjmanipError, ValueError):
    """An array or a set of blocks has the wrong shape.

    Attributes
    ----------
    name : str
        What was being checked.
    expected : Any
        The expected shape or size.
    actual : Any
        The shape or size received.
    hint : str, optional
        How to fix it, appended to the message.
    """

    def __init__(self, name: str, expected: Any, actual: Any, hint: str = "") -> None:
        self.name = name
        self.expected = expected
        self.actual = actual
        msg = f"{name} has shape {actual}, expected {expected}"
        if hint:
            msg += f"; {hint}"
        super().__init__(msg)


class NonFiniteInputError(FjmanipError, ValueError):
    """An input array contains NaN or infinity.

    Attributes
    ----------
    name : str
        The input's name.
    indices : list of int
        Flat indices of the non-finite entries.
    """

    def __init__(self, name: str, indices: list[int]) -> None:
        self.name = name
        self.indices = list(indices)
        super().__init__(
            f"{name} contains NaN or infinite values at flat indices {self.indices[:10]}"
        )


class WorkspaceError(FjmanipError, ValueError):
    """A commanded point lies outside the robot's reachable workspace.

    Attributes
    ----------
    point : numpy.ndarray
        The unreachable point, shape (m,).
    reason : str
        Why it is unreachable.
    time : float or None
        The trajectory time of that point (s), if known.
    reach : float or None
        The robot's reach (m), if known.
    """

    def __init__(
        self, point: Any, reason: str, time: float | None = None, reach: float | None = None
    ) -> None:
        self.point = point
        self.reason = reason
        self.time = time
        self.reach = reach
        where = f" at t = {time:.3f} s" if time is not None else ""
        super().__init__(f"point {point}{where} is outside the workspace: {reason}")


class PathError(WorkspaceError):
    """No usable path: out of reach, past the joint limits or near a singularity.

    A :class:`WorkspaceError` whose message leads with the start it was tried from.

    Attributes
    ----------
    point : numpy.ndarray
        The path's start, shape (m,).
    reason : str
        Why no path will do, and what to change.
    """

    def __init__(self, point: Any, reason: str, reach: float | None = None) -> None:
        super().__init__(point, reason, None, reach)
        self.args = (f"no usable path from {point}: {reason}",)

    def __str__(self) -> str:
        return str(self.args[0])


class SimulationDiverged(FjmanipError, RuntimeError):
    """A simulation produced non-finite or unbounded values and was stopped.

    Attributes
    ----------
    time : float
        Simulation time (s) at which divergence was detected.
    quantity : str
        Which signal diverged (e.g. ``"q"``, ``"tau"``).
    value : float
        The offending value (largest magnitude or NaN).
    result : Any
        The partial result up to the last good sample (a ``SimulationResult``),
        or ``None``.
    """

    def __init__(self, time: float, quantity: str, value: float, result: Any = None) -> None:
        self.time = float(time)
        self.quantity = quantity
        self.value = float(value)
        self.result = result
        super().__init__(
            f"simulation diverged at t = {self.time:.4f} s: {quantity} reached {self.value:.6g}; "
            f"the partial result up to there is in the exception's .result attribute"
        )


class OptionalDependencyError(FjmanipError, ImportError):
    """An optional dependency is missing.

    Attributes
    ----------
    package : str
        The missing package.
    extra : str or None
        The pip extra that installs it, if one does.
    how : str, optional
        How to get it, when not by an extra (replaces the pip hint in the message).
    """

    def __init__(self, package: str, extra: str | None, how: str | None = None) -> None:
        self.package = package
        self.extra = extra
        how = how or f"install it with pip install 'fjmanip[{extra}]'"
        super().__init__(f"{package} is required for this feature; {how}")


class ControllerError(FjmanipError, RuntimeError):
    """The controller raised, or returned something that is not a torque vector.

    The original exception is chained (``__cause__``).

    Attributes
    ----------
    time : float
        Simulation time of the failing call, s.
    controller : str
        The controller's name.
    reason : str
        What went wrong.
    result : Any
        The partial result up to the last good sample (a ``SimulationResult``).
    """

    def __init__(self, time: float, controller: str, reason: str, result: Any = None) -> None:
        self.time = float(time)
        self.controller = controller
        self.reason = reason
        self.result = result
        super().__init__(
            f"controller {controller!r} failed at t = {self.time:.4f} s: {reason}; the partial "
            "result up to there is in the exception's .result attribute"
        )


class OutputPathError(FjmanipError, OSError):
    """A file or folder to write cannot be written.

    Attributes
    ----------
    path : str
        The path.
    reason : str
        Why (not a folder, no permission, ...).
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = str(path)
        self.reason = reason
        super().__init__(f"cannot write to {self.path!r}: {reason}")


class ClusterError(FjmanipError, ConnectionError):
    """A Dask cluster stopped answering during a campaign (a lost scheduler or workers).

    Attributes
    ----------
    address : str
        The scheduler's address (or ``"the local cluster"``).
    reason : str
        What happened, how far the campaign got, and what was kept.
    """

    def __init__(self, address: str, reason: str) -> None:
        self.address = str(address)
        self.reason = reason
        super().__init__(f"the Dask cluster at {self.address} failed: {reason}")


class MemoryLimitError(FjmanipError, MemoryError):
    """A run would need more memory than the machine has; refused before allocating.

    Attributes
    ----------
    needed : int
        Estimated bytes.
    available : int
        Bytes of physical memory.
    hint : str
        How to make the run fit.
    """

    def __init__(self, needed: int, available: int, hint: str) -> None:
        self.needed = int(needed)
        self.available = int(available)
        self.hint = hint
        super().__init__(
            f"the run would need about {_bytes(needed)} of memory, more than this machine's "
            f"{_bytes(available)}; {hint}"
        )


class MotorConfigError(ParameterError):
    """A motor-layer TOML file (or table) has a wrong, missing or unknown entry.

    Attributes
    ----------
    source : str
        The file (or ``"<dict>"``).
    key : str
        The offending entry, e.g. ``"stiffness.k"``.
    unknown : bool
        Whether the entry is not one the reader knows (a typo).
    """

    def __init__(
        self, source: str, key: str, value: Any, requirement: str, unknown: bool = False
    ) -> None:
        self.source = source
        self.key = key
        self.unknown = unknown
        super().__init__(key, value, requirement)

    def __str__(self) -> str:
        if self.unknown:
            return f"{self.source}: unknown entry {self.key}; known: {self.requirement}"
        return (
            f"{self.source}: entry {self.key} = {self.value!r} is invalid: it must be "
            f"{self.requirement}"
        )


class FjmanipWarning(UserWarning):
    """Root of fjmanip's warnings."""


class SingularityWarning(FjmanipWarning):
    """The output Jacobian is near (or passes through) a singularity along a path.

    Attributes
    ----------
    time : float or None
        When, s (the first sample after a crossing, or the nearest approach).
    crossing : bool
        True where det J_y changed sign (the arm changed branch), False for a near miss.
    """

    def __init__(self, message: str, time: float | None = None, crossing: bool = False) -> None:
        super().__init__(message)
        self.time = time
        self.crossing = crossing

    def __reduce__(self) -> tuple[Any, tuple[object, ...]]:
        """Pickle with the time and the kind (for runs in other processes)."""
        return (type(self), (str(self), self.time, self.crossing))


class JointLimitWarning(FjmanipWarning):
    """A run left a joint's position limits (read from the URDF)."""


class InertiaWarning(FjmanipWarning):
    """A URDF link's inertia no rigid body can have but loads (a triangle inequality broken).

    Attributes
    ----------
    link : str
        The link.
    moments : tuple of float
        Its principal moments, kg·m², ascending.
    """

    def __init__(self, message: str, link: str = "", moments: tuple[float, ...] = ()) -> None:
        self.link = link
        self.moments = moments
        super().__init__(message)


class SamplingWarning(FjmanipWarning):
    """A plant mode is faster than the control rate can represent (beyond π/dt)."""


class ModelCouplingWarning(FjmanipWarning):
    """A law that inverts the reduced model (S = 0) is designed on a coupled plant.

    The plant's rotors couple inertially to its links (coupling ``"constant"`` or
    ``"rotor_bodies"``), which the law leaves out.

    Attributes
    ----------
    coupling : str
        The nominal plant's coupling mode.
    """

    def __init__(self, message: str, coupling: str = "") -> None:
        super().__init__(message)
        self.coupling = coupling

    def __reduce__(self) -> tuple[Any, tuple[object, ...]]:
        """Pickle with the coupling (for runs in other processes)."""
        return (type(self), (str(self), self.coupling))


class CompiledModuleWarning(FjmanipWarning):
    """The compiled module is present but cannot be used; the NumPy/Python paths run."""


def _bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.1f} {unit}"
        n /= 1024.0
    return f"{n:.1f} PiB"  # pragma: no cover
