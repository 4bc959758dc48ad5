"""Simulation results: named, typed signals, metadata, one-file atomic save and load.

File layout (``.npz``, readable with NumPy alone, ``allow_pickle=False``; stored without
compression: deflate saves about a fifth of a float64 time series and costs ten times
the write, so long runs are written in a fraction of a second; compressed files load
too):

* ``signal/<name>``: the arrays of :data:`SIGNALS` (one row per logged sample);
* ``log/<name>``: the controller's logged internals (gain histories, ...);
* ``__metadata__``: a 0-d unicode array holding one JSON document
  ``{"format": 2, "status": ..., "diverged_at": ..., "metadata": {...}}``.

``np.load(path)["__metadata__"].item()`` gives the JSON text. Results written by fjmanip
0.1 (a ``.npz`` of arrays plus a ``.json`` beside it) still load.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from .._optional import optional_import as _optional
from ..errors import ResultFileError, SignalNotFoundError
from ..io import atomic_write_bytes, to_jsonable

if TYPE_CHECKING:  # optional dependencies, imported by the methods that need them
    import control
    import pandas
    import xarray
    from matplotlib.figure import Figure

__all__ = ["FORMAT_VERSION", "SIGNALS", "SimulationResult"]

#: Version of the one-file layout written by :meth:`SimulationResult.save`.
FORMAT_VERSION = 2

#: Names of the array signals of a :class:`SimulationResult`, with their shapes.
SIGNALS: dict[str, str] = {
    "t": "(N,) s, control sample times",
    "q": "(N, n) rad, link angles",
    "dq": "(N, n) rad/s, link rates",
    "qm": "(N, n) rad, motor angles",
    "dqm": "(N, n) rad/s, motor rates",
    "tau": "(N, n) N·m, motor torque held over each sample",
    "x": "(N, m) output position part (m for task space), the end-effector path",
    "xdot": "(N, m) its rate",
    "ee_position": "(N, 3) m, end-effector origin in the world",
    "y": "(N, m) plant output α x + ẋ (6)",
    "y_m": "(N, m) ideal-model output (7b)",
    "e_y": "(N, m) output error y_m − y (8)",
    "x_m": "(N, n_m) ideal-model state",
    "u_m": "(N, p_m) ideal-model input [x_rd; ẋ_rd]",
    "base_pose": "(N, 7) free-floating base only: position (m) and quaternion (x, y, z, w)",
    "base_twist": "(N, 6) free-floating base only: body-frame linear (m/s), angular (rad/s)",
    "friction_bristle": "(N, n) rad, LuGre link-side friction only: bristle deflection z",
    "motor_friction_bristle": "(N, n) rad, LuGre motor-side friction only: bristle deflection",
    "hysteresis_torque": "(N, n) N·m, hysteresis only: its torque F in the transmission",
    "joint_torque": "(N, n) N·m, the torque each transmission carries (spring, damping, "
    "backlash, hysteresis): what a joint-torque sensor reads",
    "joint_torque_measured": "(N, n) N·m, joint-torque sensing only: the reading the "
    "controller was given (noise, quantisation, delay)",
    "motor_angle": "(N, n) rad, with a gear ratio only: the motor encoder's angle N q_m",
    "motor_torque": "(N, n) N·m, with a gear ratio only: the motor's torque τ / N",
}

#: The drive's internal states, in the order they follow the state's other parts.
_INTERNAL_SIGNALS = ("friction_bristle", "motor_friction_bristle", "hysteresis_torque")
_DRIVE_SIGNALS = ("joint_torque", "joint_torque_measured", "motor_angle", "motor_torque")
_JOINT_SIGNALS = ("q", "dq", "qm", "dqm", "tau", *_INTERNAL_SIGNALS, *_DRIVE_SIGNALS)
_OUTPUT_SIGNALS = ("x", "xdot", "y", "y_m", "e_y")
_BASE_COMPONENTS = {
    "base_pose": ("x", "y", "z", "qx", "qy", "qz", "qw"),
    "base_twist": ("vx", "vy", "vz", "wx", "wy", "wz"),
}
_META_KEY = "__metadata__"


def _rate(unit: str) -> str:
    return f"{unit}/s" if unit else ""


#: Signals that share a width: the joints' (n), the output's (m), and fixed ones.
_WIDTH_GROUPS: tuple[tuple[str, ...], ...] = (
    _JOINT_SIGNALS,
    ("x", "xdot", "y", "y_m", "e_y"),
)
_FIXED_WIDTH = {"ee_position": 3, "base_pose": 7, "base_twist": 6}


def _layout_problem(header: Any, signals: dict[str, NDArray[Any]]) -> str | None:
    """What is wrong with a loaded result's layout (format, metadata types, shapes), or None."""
    if not isinstance(header, dict):
        return "the metadata is not a JSON object"
    fmt = header.get("format", 1)
    if not isinstance(fmt, int) or isinstance(fmt, bool) or fmt > FORMAT_VERSION:
        return (
            f"format {fmt!r}: written by a newer fjmanip or something else; this one reads "
            f"formats up to {FORMAT_VERSION} (upgrade fjmanip)"
        )
    if not isinstance(header["metadata"], dict):
        return f"metadata is a {type(header['metadata']).__name__}, not a JSON object"
    if header["status"] not in ("ok", "diverged", "failed"):
        return f"status {header['status']!r}, expected 'ok', 'diverged' or 'failed'"
    d = header["diverged_at"]
    if d is not None and (isinstance(d, bool) or not isinstance(d, int | float)):
        return f"diverged_at {d!r}, expected a time in s or null"
    t = signals["t"]
    if t.ndim != 1 or t.dtype.kind != "f":
        return f"signal/t has shape {t.shape} and dtype {t.dtype}: expected (N,) float"
    for name, a in signals.items():
        if a.dtype.kind not in "fiu":
            return f"signal/{name} has dtype {a.dtype}: expected numbers"
        if name != "t" and (a.ndim != 2 or a.shape[0] != t.shape[0]):
            return f"signal/{name} has shape {a.shape}: expected ({t.shape[0]}, width), as t"
        if name in _FIXED_WIDTH and a.shape[1] != _FIXED_WIDTH[name]:
            return f"signal/{name} has width {a.shape[1]}, expected {_FIXED_WIDTH[name]}"
    for group in _WIDTH_GROUPS:
        widths = {k: signals[k].shape[1] for k in group if k in signals}
        if len(set(widths.values())) > 1:
            return f"signals of one width differ: {widths}"
    if not np.all(np.isfinite(t)):
        k = int(np.flatnonzero(~np.isfinite(t))[0])
        return f"signal/t is not finite at sample {k}"
    step = np.diff(t)
    if np.any(step <= 0):
        k = int(np.flatnonzero(step <= 0)[0])
        return f"signal/t does not increase at sample {k + 1} ({t[k + 1]:.9g} s after {t[k]:.9g} s)"
    if header["status"] == "ok":  # a partial result may end on the value that diverged
        for name, a in signals.items():
            bad = ~np.isfinite(a)
            if np.any(bad):
                k = int(np.argwhere(bad)[0][0])
                return (f"signal/{name} is not finite at t = {t[k]:.6g} s, in a run whose status "
                        "is ok")  # fmt: skip
    return None


@dataclass(eq=False)
class SimulationResult:
    """The outcome of :func:`fjmanip.simulate`: one row per logged control sample.

    Attributes
    ----------
    signals : dict of str to numpy.ndarray
        The named arrays of :data:`SIGNALS`; each also a typed property (:attr:`q`, ...).
    controller_log : dict of str to numpy.ndarray
        The controller's logged internals (gain histories K_e, K_x, K_u, ...);
        :meth:`log` reads one with a clear error.
    metadata : dict
        Parameters of the plant, controller, output, ideal model and trajectory,
        integration settings, package versions, wall time.
    status : {"ok", "diverged"}
        Whether the run finished.
    diverged_at : float or None
        Time of divergence, s.
    """

    signals: dict[str, NDArray[np.float64]]
    controller_log: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    metadata: dict[str, Any] = field(default_factory=dict)
    status: Literal["ok", "diverged"] | str = "ok"
    diverged_at: float | None = None

    # ------------------------------------------------------------------ signals
    def signal(self, name: str) -> NDArray[np.float64]:
        """One signal by name, with the names that exist in the error.

        Parameters
        ----------
        name : str
            A name of :data:`SIGNALS`.
        """
        try:
            return self.signals[name]
        except KeyError:
            raise SignalNotFoundError(name, sorted(self.signals)) from None

    def log(self, name: str) -> NDArray[np.float64]:
        """One controller log by name (e.g. ``"K_e"``), with a clear error.

        Parameters
        ----------
        name : str
            A key of :attr:`controller_log`.
        """
        try:
            return self.controller_log[name]
        except KeyError:
            raise SignalNotFoundError(name, sorted(self.controller_log)) from None

    @property
    def t(self) -> NDArray[np.float64]:
        """Sample times, shape (N,), s."""
        return self.signal("t")

    @property
    def q(self) -> NDArray[np.float64]:
        """Link angles, shape (N, n), rad (m for prismatic joints)."""
        return self.signal("q")

    @property
    def dq(self) -> NDArray[np.float64]:
        """Link rates, shape (N, n), rad/s."""
        return self.signal("dq")

    @property
    def qm(self) -> NDArray[np.float64]:
        """Motor angles, shape (N, n), rad."""
        return self.signal("qm")

    @property
    def dqm(self) -> NDArray[np.float64]:
        """Motor rates, shape (N, n), rad/s."""
        return self.signal("dqm")

    @property
    def tau(self) -> NDArray[np.float64]:
        """Motor torque held over each sample, shape (N, n), N·m."""
        return self.signal("tau")

    @property
    def x(self) -> NDArray[np.float64]:
        """Output position part, shape (N, m) (the end-effector path in task space)."""
        return self.signal("x")

    @property
    def xdot(self) -> NDArray[np.float64]:
        """Its rate, shape (N, m)."""
        return self.signal("xdot")

    @property
    def ee_position(self) -> NDArray[np.float64]:
        """End-effector origin in the world, shape (N, 3), m."""
        return self.signal("ee_position")

    @property
    def y(self) -> NDArray[np.float64]:
        """Plant output α x + ẋ (6), shape (N, m)."""
        return self.signal("y")

    @property
    def y_m(self) -> NDArray[np.float64]:
        """Ideal-model output (7b), shape (N, m)."""
        return self.signal("y_m")

    @property
    def e_y(self) -> NDArray[np.float64]:
        """Output error y_m − y (8), shape (N, m)."""
        return self.signal("e_y")

    @property
    def x_m(self) -> NDArray[np.float64]:
        """Ideal-model state, shape (N, n_m)."""
        return self.signal("x_m")

    @property
    def u_m(self) -> NDArray[np.float64]:
        """Ideal-model input [x_rd; ẋ_rd], shape (N, p_m)."""
        return self.signal("u_m")

    @property
    def path(self) -> NDArray[np.float64]:
        """The achieved output path x (end-effector path for task outputs), (N, m)."""
        return self.signal("x")

    def states(self, index: Any = slice(None)) -> NDArray[np.float64]:
        """The plant states of logged samples, shape (K, plant.state_size).

        Rows z = [q, q_m, q̇, q̇_m] as the plants define them, followed on a free-floating
        base by its pose and twist (:class:`~fjmanip.FreeFloatingPlant`) and then by the
        drive's internal states (LuGre bristles, hysteresis), so that
        ``plant.kinematics(result.states()[i])`` gives what the outputs saw at sample i.

        Parameters
        ----------
        index : slice or array_like of int, optional
            Which samples (all by default); only those rows are assembled.
        """
        names = ["q", "qm", "dq", "dqm"]
        names += [k for k in ("base_pose", "base_twist") if k in self.signals]
        names += [k for k in _INTERNAL_SIGNALS if k in self.signals]
        return np.concatenate([self.signal(k)[index] for k in names], axis=1)

    def __len__(self) -> int:
        return int(self.signals["t"].shape[0])

    # ------------------------------------------------------------------ labels
    @property
    def joint_names(self) -> list[str]:
        """Joint names (from the plant's metadata, else ``q1, q2, ...``)."""
        n = self.signals["q"].shape[1] if "q" in self.signals else 0
        names = self.metadata.get("plant", {}).get("joints")
        return list(names) if names and len(names) == n else [f"q{i + 1}" for i in range(n)]

    @property
    def output_labels(self) -> list[str]:
        """A label per output component with its unit, e.g. ``["x (m)", "rz (rad)"]``."""
        m = self.signals["x"].shape[1] if "x" in self.signals else 0
        labels = self.metadata.get("output", {}).get("labels")
        return list(labels) if labels and len(labels) == m else [f"x{i + 1}" for i in range(m)]

    def components(self, name: str) -> list[str]:
        """Component names of one signal (joints, output components, x/y/z, or indices).

        Parameters
        ----------
        name : str
            A name of :data:`SIGNALS`.
        """
        a = self.signal(name)
        if name in _JOINT_SIGNALS:
            return self.joint_names
        if name in _OUTPUT_SIGNALS:
            return [lab.split(" (")[0] for lab in self.output_labels]
        if name == "ee_position":
            return ["x", "y", "z"]
        if name in _BASE_COMPONENTS:
            return list(_BASE_COMPONENTS[name])
        return [str(i) for i in range(a.shape[1])] if a.ndim == 2 else []

    def summary(self) -> dict[str, Any]:
        """The run's summary: the fields of ``fjmanip simulate``'s ``summary.json``.

        Status (``ok``, ``unverified``, ``diverged`` or ``failed``) and its reasons in
        ``checks.flags``, errors per output component after the transient, efforts and
        joint-limit excursions per joint, and, for designed gains, the design and its
        verification runs. :func:`fjmanip.simulate` attaches it to every result, a
        partial one included; it is saved and loaded with the result.

        Raises
        ------
        ParameterError
            For a result that did not come from :func:`fjmanip.simulate` (a loop run
            with :func:`fjmanip.loop.run_loop` directly carries none).
        """
        found = self.metadata.get("summary")
        if found is None:
            from ..errors import ParameterError

            raise ParameterError(
                "summary", None, "a result of fjmanip.simulate (run_loop attaches none)"
            )
        return json.loads(json.dumps(to_jsonable(found)))

    def units(self, name: str) -> list[str]:
        """The SI unit of each component of one signal (``""`` where it is not fixed).

        Parameters
        ----------
        name : str
            A name of :data:`SIGNALS`.
        """
        if name == "t":
            return ["s"]
        comps = self.components(name)
        if name in _JOINT_SIGNALS:
            types = self.metadata.get("plant", {}).get("joint_types") or []
            pos = ["m" if "Prismatic" in t or t.startswith("JointModelP") else "rad" for t in types]
            pos = pos if len(pos) == len(comps) else ["rad"] * len(comps)
            if name in ("q", "qm", "motor_angle", "friction_bristle", "motor_friction_bristle"):
                return pos
            if name in ("tau", "hysteresis_torque", *_DRIVE_SIGNALS):
                return ["N" if u == "m" else "N·m" for u in pos]
            return [_rate(u) for u in pos]
        if name in _OUTPUT_SIGNALS:
            pos = [
                lab.split(" (")[1].rstrip(")") if " (" in lab else "" for lab in self.output_labels
            ]
            return pos if name == "x" else [_rate(u) for u in pos]
        if name == "ee_position":
            return ["m"] * 3
        if name == "base_pose":
            return ["m"] * 3 + [""] * 4
        if name == "base_twist":
            return ["m/s"] * 3 + ["rad/s"] * 3
        return [""] * len(comps)

    # ------------------------------------------------------------------ conversions
    def to_pandas(self, tidy: bool = False) -> pandas.DataFrame:
        """The signals as a pandas DataFrame (optional extra ``fjmanip[data]``).

        Parameters
        ----------
        tidy : bool, optional
            ``False`` (default): one row per sample, indexed by ``t`` (s), with a column
            per (signal, component) pair; ``frame.attrs["units"]`` maps each column to
            its unit and ``frame.attrs["metadata"]`` holds the run's metadata.
            ``True``: the long form, one row per (t, signal, component) with columns
            ``t, signal, component, value, unit``.
        """
        pd = _optional("pandas", "data")
        names = [k for k in SIGNALS if k in self.signals and k != "t"]
        t = self.t
        if tidy:
            parts = []
            for name in names:
                a = self.signals[name].reshape(len(t), -1)
                for j, (c, u) in enumerate(
                    zip(self.components(name), self.units(name), strict=True)
                ):
                    parts.append(
                        pd.DataFrame(
                            {"t": t, "signal": name, "component": c, "value": a[:, j], "unit": u}
                        )
                    )
            frame = pd.concat(parts, ignore_index=True)
        else:
            cols, units, data = [], {}, []
            for name in names:
                a = self.signals[name].reshape(len(t), -1)
                for j, (c, u) in enumerate(
                    zip(self.components(name), self.units(name), strict=True)
                ):
                    cols.append((name, c))
                    units[(name, c)] = u
                    data.append(a[:, j])
            index = pd.Index(t, name="t")
            columns = pd.MultiIndex.from_tuples(cols, names=["signal", "component"])
            frame = pd.DataFrame(
                np.column_stack(data) if data else None, index=index, columns=columns
            )
            frame.attrs["units"] = units
        frame.attrs["metadata"] = to_jsonable(self._header())
        return frame

    def to_xarray(self) -> xarray.Dataset:
        """The signals as an xarray Dataset (optional extra ``fjmanip[data]``).

        One data variable per signal with dimensions (``time``, ``<signal>_component``),
        the component names as coordinates, ``attrs["units"]`` per variable (a list, one
        per component), and the run's status and metadata (JSON) in the dataset's attrs.
        """
        xr = _optional("xarray", "data")
        variables: dict[str, Any] = {}
        for name in SIGNALS:
            if name == "t" or name not in self.signals:
                continue
            dim = f"{name}_component"
            variables[name] = xr.Variable(
                ("time", dim),
                self.signals[name],
                attrs={"units": self.units(name), "description": SIGNALS[name]},
            )
        coords: dict[str, Any] = {"time": ("time", self.t, {"units": "s"})}
        for name in variables:
            coords[f"{name}_component"] = self.components(name)
        header = self._header()
        attrs: dict[str, Any] = {
            "status": self.status,
            "metadata": json.dumps(to_jsonable(header["metadata"])),
        }
        if self.diverged_at is not None:
            attrs["diverged_at"] = self.diverged_at
        return xr.Dataset(variables, coords=coords, attrs=attrs)

    def to_control(self) -> control.TimeResponseData:
        """The run as python-control's ``TimeResponseData`` (optional extra ``control``).

        Inputs are the motor torques τ, outputs the plant output y = α x + ẋ, states
        z = [q, q_m, q̇, q̇_m], each over the sample times.
        """
        ct = _optional("control", "control")
        states = np.hstack([self.q, self.qm, self.dq, self.dqm])
        joints = self.joint_names
        return ct.TimeResponseData(
            self.t,
            self.y.T,
            states=states.T,
            inputs=self.tau.T,
            output_labels=[f"y_{c}" for c in self.components("y")],
            input_labels=[f"tau_{j}" for j in joints],
            state_labels=[f"{p}_{j}" for p in ("q", "qm", "dq", "dqm") for j in joints],
            title=f"fjmanip run ({self.status})",
            success=self.status == "ok",
        )

    def plot(self, trajectory: Any = None, title: str = "") -> list[Figure]:
        """The standard figures of this run: path, torques, gain histories.

        Parameters
        ----------
        trajectory : PolylineTrajectory, optional
            Drawn as the commanded path in the path figure of a 2-D output.
        title : str, optional
            Figure title prefix.
        """
        from .figures import case_figures  # matplotlib only when asked for

        return [fig for _, fig in case_figures(self, trajectory, title)]

    def animate(
        self, path: str | Path, link: Any = None, *, speed: float = 4.0, fps: float = 20.0,
        trajectory: Any = None, progress: bool = True,
    ) -> Path:  # fmt: skip
        """Write the run as an animation (MP4, or GIF; :mod:`fjmanip.result.animation`).

        Parameters
        ----------
        path : str or pathlib.Path
            ``.mp4`` or ``.gif`` file.
        link : LinkModel, optional
            The arm; loaded again from the metadata's robot name when not given.
        speed : float, optional
            Speed-up over real time.
        fps : float, optional
            Frames per second.
        trajectory : PolylineTrajectory, optional
            Drawn as the desired path.
        progress : bool, optional
            Print the rendering's progress.
        """
        from .animation import animate, link_from_metadata

        arm = link_from_metadata(self) if link is None else link
        return animate(self, arm, path, speed=speed, fps=fps, trajectory=trajectory,
                       progress=progress)  # fmt: skip

    def replay(self, path: str | Path, link: Any = None, *, speed: float = 1.0) -> Path:
        """Export a self-contained 3-D HTML replay (meshcat; :mod:`fjmanip.result.replay`).

        Parameters
        ----------
        path : str or pathlib.Path
            The ``.html`` file.
        link : LinkModel, optional
            The arm; loaded again from the metadata's robot name when not given.
        speed : float, optional
            Speed-up of the animation track.
        """
        from .replay import replay_html

        return replay_html(self, path, link, speed=speed)

    # ------------------------------------------------------------------ files
    def _header(self) -> dict[str, Any]:
        return {
            "format": FORMAT_VERSION,
            "status": self.status,
            "diverged_at": self.diverged_at,
            "metadata": self.metadata,
        }

    def save(self, path: str | Path) -> Path:
        """Save to one ``.npz`` file (layout in the module docstring), atomically.

        Parameters
        ----------
        path : str or pathlib.Path
            The file; ``.npz`` is appended when missing.

        Returns
        -------
        pathlib.Path
            The file written.
        """
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(".npz")
        arrays: dict[str, NDArray[Any]] = {f"signal/{k}": v for k, v in self.signals.items()}
        arrays.update({f"log/{k}": v for k, v in self.controller_log.items()})
        arrays[_META_KEY] = np.array(json.dumps(to_jsonable(self._header()), allow_nan=False))
        atomic_write_bytes(p, lambda fh: np.savez(fh, **arrays))  # type: ignore[arg-type]
        return p

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """Load a result written by :meth:`save` (or by fjmanip 0.1: ``.npz`` + ``.json``).

        Parameters
        ----------
        path : str or pathlib.Path
            The ``.npz`` file (``.npz`` is appended when missing).

        Raises
        ------
        ResultFileError
            If the file is missing, not a ``.npz`` (truncated or another format), or its
            metadata is missing or not valid JSON; ``.reason`` says which.
        """
        p = Path(path)
        if p.is_dir():
            inside = sorted(q.name for q in p.glob("*.npz"))[:3]
            hint = f" (it holds {', '.join(inside)})" if inside else ""
            raise ResultFileError(str(p), f"a folder, not a result file: give the .npz{hint}")
        if p.suffix != ".npz":
            p = p.with_suffix(".npz")
        if not p.is_file():
            given = "" if str(p) == str(path) else f" (looked for {p.name}, from {str(path)!r})"
            raise ResultFileError(str(p), f"no such file{given}")
        try:
            with np.load(p, allow_pickle=False) as z:
                files = list(z.files)
                signals = {k[7:]: z[k] for k in files if k.startswith("signal/")}
                log = {k[4:]: z[k] for k in files if k.startswith("log/")}
                text = str(z[_META_KEY].item()) if _META_KEY in files else None
        except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
            raise ResultFileError(
                str(p), f"not a readable .npz file (truncated, or not written by fjmanip): {exc}"
            ) from exc
        if "t" not in signals:
            raise ResultFileError(str(p), "no signal/t array: not an fjmanip result")
        source = f"{p.name}:{_META_KEY}"
        if text is None:  # the fjmanip 0.1 layout: metadata in a .json beside the arrays
            side = p.with_suffix(".json")
            if not side.is_file():
                raise ResultFileError(
                    str(p), f"no metadata inside and no {side.name} beside it (fjmanip 0.1 layout)"
                )
            text, source = side.read_text(), side.name
        try:
            header = json.loads(text)
            meta, status, diverged_at = header["metadata"], header["status"], header["diverged_at"]
        except (json.JSONDecodeError, KeyError, TypeError) as exc:
            raise ResultFileError(str(p), f"metadata in {source} is not valid: {exc!r}") from exc
        why = _layout_problem(header, signals)
        if why is not None:
            raise ResultFileError(str(p), why)
        return cls(signals, log, meta, status, diverged_at)
