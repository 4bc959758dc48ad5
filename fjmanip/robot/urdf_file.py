"""Reading a URDF file: Pinocchio's model of it, and the checks Pinocchio's reader omits.

Pinocchio's URDF reader (urdfdom) takes an unreadable number (``inf``) as zero, accepts a
negative mass or an inertia no body has, and ignores ``<mimic>``; one linear pass over the
file (:func:`scan_urdf`) reads the numbers as written and lists the mimic joints, and the
bodies Pinocchio built are checked too (:func:`check_bodies`).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

from ..errors import RobotLoadError

__all__ = ["check_bodies", "load_urdf", "scan_urdf"]


def load_urdf(path: Path) -> tuple[pin.Model, dict[str, str]]:
    """Pinocchio's model of a URDF file and its mimic joints, the file checked.

    A file Pinocchio refuses is explained where the XML itself is broken; the
    ``<inertial>`` entries are checked as written (:func:`scan_urdf`) and the bodies as
    Pinocchio built them (:func:`check_bodies`).
    """
    if not path.is_file():
        raise RobotLoadError(str(path), "no such file")
    mimics = scan_urdf(path)  # first: what it refuses never reaches urdfdom's own printing
    failed: Exception | None = None
    with _captured_stderr() as said:
        try:
            model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError) as exc:
            failed = exc
    if failed is not None:  # the parser's lines, read once it has let go of stderr
        lines = [x.strip() for x in said.text().splitlines() if x.strip()]
        parser = f"; the URDF parser said: {' '.join(lines[:4])}" if lines else ""
        raise RobotLoadError(
            str(path), f"Pinocchio could not build a model ({failed}){parser}"
        ) from failed
    if said.text().strip():  # the parser's own notes on a file it did read: passed on
        import warnings

        warnings.warn(f"{path.name}: the URDF parser said: {said.text().strip()[:500]}",
                      stacklevel=2)  # fmt: skip
    check_bodies(model, path)
    return model, mimics


class _Captured:
    """What a native library wrote to file descriptor 2 while captured."""

    def __init__(self) -> None:
        self._text = ""

    def text(self) -> str:
        return self._text


@contextlib.contextmanager
def _captured_stderr() -> Iterator[_Captured]:
    """Capture what native code (urdfdom's C++) prints to stderr, at the descriptor level.

    urdfdom reports a file it cannot read on the process's stderr before it raises; the
    user should get one clear line, naming the file, with what the parser said inside it.
    """
    import os
    import sys
    import tempfile

    out = _Captured()
    fd = 2  # native code writes to the descriptor, whatever sys.stderr is (pytest, Jupyter)
    try:
        os.fstat(fd)
    except OSError:  # no descriptor 2 at all: nothing to capture
        yield out
        return
    with contextlib.suppress(AttributeError, OSError, ValueError):
        sys.stderr.flush()
    saved = os.dup(fd)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), fd)
        try:
            yield out
        finally:
            os.dup2(saved, fd)
            os.close(saved)
            tmp.seek(0)
            out._text = tmp.read().decode("utf-8", "replace")


_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
#: A link's rotational inertia whose smallest eigenvalue is below −(this × its largest +
#: :data:`_PSD_FLOOR`) is not positive semi-definite: CAD exports leave rounding-level
#: negatives on small links (iCub's, TIAGo's antennas), which pass.
_PSD_TOLERANCE, _PSD_FLOOR = 1e-6, 1e-6  # -, kg·m²
#: Relative slack on the triangle inequality of the principal moments (CAD rounding).
_TRIANGLE_TOLERANCE = 1e-3
#: The first read of a URDF (bytes); each next read is as long as all before it.
_FIRST_READ = 2**20


def _doubling_reads(f: BinaryIO, first: int) -> Iterator[bytes]:
    """A file's bytes in reads of ``first`` bytes, then each as long as all before it.

    A parser fed this way rescans an unfinished token (a long comment) at most a
    logarithmic number of times, so that the whole pass is linear in the file's size.
    """
    fed = 0
    while chunk := f.read(max(first, fed)):
        fed += len(chunk)
        yield chunk


class _UrdfScan:
    """The target of one pass over a URDF's XML (:func:`scan_urdf`): a stack of open tags."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.stack: list[str] = []
        self.mimics: dict[str, str] = {}
        self.joint = self.link = "?"
        self.inertial: dict[str, dict[str, str]] = {}

    def start(self, tag: str, attrs: dict[str, str]) -> None:
        stack = self.stack
        parent = stack[-1] if stack else None
        if parent is None and tag != "robot":
            raise RobotLoadError(str(self.path), f"root element is <{tag}>, expected <robot>")
        if parent == "robot":
            if tag == "joint":
                self.joint = attrs.get("name", "?")
            elif tag == "link":
                self.link, self.inertial = attrs.get("name", "?"), {}
        elif parent == "inertial" and tag in ("mass", "inertia") and stack[-2] == "link":
            self.inertial[tag] = attrs
        elif parent == "joint" and tag == "mimic" and stack[-2] == "robot":
            self.mimics[self.joint] = attrs.get("joint", "?")
        stack.append(tag)

    def end(self, tag: str) -> None:
        self.stack.pop()
        if tag == "link" and self.stack == ["robot"] and self.inertial:
            _check_inertial(self.path, self.link, self.inertial)

    def close(self) -> None:
        """The end of the document (nothing to return)."""


def scan_urdf(path: Path) -> dict[str, str]:
    """One pass over a URDF: refuse broken XML and impossible inertials, list the mimics.

    The file is fed to the XML parser (expat, with a :class:`_UrdfScan` as its target:
    no tree is kept) in reads that double in length, so that the pass is linear in the
    file's size and costs about what Pinocchio's own parse does (``python -m benchmarks
    urdf``). Python's incremental parse in fixed reads (``ElementTree.iterparse``) is
    quadratic in the length of one long token: minutes on a comment of tens of MB.

    Returns
    -------
    dict of str to str
        Each mimic joint and the joint it follows.

    Raises
    ------
    RobotLoadError
        Malformed XML, a root other than ``<robot>``, or an impossible ``<inertial>``
        (:func:`_check_inertial`).
    """
    scan = _UrdfScan(path)
    parser = ElementTree.XMLParser(target=scan)
    try:
        with path.open("rb") as f:
            for chunk in _doubling_reads(f, _FIRST_READ):
                parser.feed(chunk)
        parser.close()
    except ElementTree.ParseError as exc:
        raise RobotLoadError(str(path), f"malformed XML ({exc})") from None
    return scan.mimics


def _check_inertial(path: Path, link: str, inertial: dict[str, dict[str, str]]) -> None:
    """Refuse an ``<inertial>`` no body can have: non-finite, negative mass, not PSD.

    Pinocchio's URDF reader (urdfdom) replaces a value it cannot read (``inf``) by zero
    and goes on, and a negative mass would only show later as a singular M(q); this
    reads the numbers as written. A triangle-inequality violation is loaded (CAD exports
    of arms in wide use, the PR2's and Romeo's, carry them) with an
    :class:`~fjmanip.errors.InertiaWarning` naming the link.

    Parameters
    ----------
    path : pathlib.Path
        The file, for messages.
    link : str
        The link's name.
    inertial : dict
        The attributes of its ``<mass>`` and ``<inertia>`` (either may be missing).
    """
    where = f"link {link!r}"
    moments = inertial.get("inertia", {})
    try:
        mass = float(inertial.get("mass", {}).get("value", "0"))
        values = [float(moments.get(k, "0")) for k in _INERTIA_KEYS]
    except ValueError as exc:
        raise RobotLoadError(str(path), f"{where}: an <inertial> value is not a number "
                                        f"({exc}); give numbers") from None  # fmt: skip
    if not (np.isfinite(mass) and np.all(np.isfinite(values))):
        raise RobotLoadError(
            str(path), f"{where}: <inertial> mass {mass} and inertia "
            f"{dict(zip(_INERTIA_KEYS, values, strict=True))} must be finite",
        )  # fmt: skip
    if mass < 0:
        raise RobotLoadError(str(path), f"{where}: mass {mass} kg; a mass is >= 0")
    xx, xy, xz, yy, yz, zz = values
    eig = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
    if _negative_moment(eig):
        raise RobotLoadError(
            str(path), f"{where}: its rotational inertia has a negative principal "
            f"moment ({eig[0]:.3g} kg·m²): not a body's; check the signs of ixy, ixz, iyz "
            "(URDF gives the inertia tensor's entries, not the products of inertia)",
        )  # fmt: skip
    if eig[0] + eig[1] < eig[2] * (1.0 - _TRIANGLE_TOLERANCE) - _PSD_FLOOR:
        import warnings

        from ..errors import InertiaWarning

        warnings.warn(
            InertiaWarning(
                f"{path.name}: {where}: its principal moments {eig[0]:.4g}, {eig[1]:.4g}, "
                f"{eig[2]:.4g} kg·m² break the triangle inequality (the two smaller sum "
                "below the largest): no rigid body has them; loaded as given (CAD exports "
                "carry such values), but check the link's <inertia>",
                link,
                tuple(float(x) for x in eig),
            ),
            stacklevel=2,
        )


def _negative_moment(eig: np.ndarray) -> bool:
    """Whether ascending principal moments hold a negative one beyond the CAD tolerance."""
    return bool(eig[0] < -(_PSD_TOLERANCE * abs(eig[-1]) + _PSD_FLOOR))


def _body_name(model: pin.Model, joint: int) -> str:
    """The link a joint moves (its first body frame), for messages."""
    for f in model.frames:
        if int(f.parentJoint) == joint and f.type == pin.FrameType.BODY:
            return str(f.name)
    return str(model.names[joint])


def check_bodies(model: pin.Model, path: Path) -> None:
    """Refuse a moving body no matter can be: massless but with rotational inertia, and so on.

    A body is what Pinocchio moves with one joint: the joint's child link and every link
    welded to it by fixed joints, their inertias summed. A link of zero mass with inertia
    welded to a massive one is harmless (example-robot-data's Bolt has such feet) and
    passes; a body with no mass but rotational inertia is refused (no distribution of
    matter has it). The checks of :func:`_check_inertial` are repeated on the bodies (finite,
    mass >= 0, positive semi-definite), which a sum of valid links always passes.
    """
    for j in range(1, model.njoints):
        body = model.inertias[j]
        mass, inertia = float(body.mass), np.array(body.inertia)
        where = f"the body moved by joint {model.names[j]!r} (link {_body_name(model, j)!r})"
        if not (np.isfinite(mass) and np.all(np.isfinite(inertia))):
            raise RobotLoadError(str(path), f"{where}: its mass or inertia is not finite")
        if mass < 0:
            raise RobotLoadError(str(path), f"{where}: mass {mass} kg; a mass is >= 0")
        eig = np.linalg.eigvalsh(inertia)
        if _negative_moment(eig):
            raise RobotLoadError(
                str(path), f"{where}: its rotational inertia has a negative principal "
                f"moment ({eig[0]:.3g} kg·m²): not a body's",
            )  # fmt: skip
        if mass == 0 and np.any(inertia != 0):
            raise RobotLoadError(
                str(path), f"{where}: zero mass but rotational inertia "
                f"(principal moments {np.round(eig, 9).tolist()} kg·m²), which no body "
                "has: give the link its mass, or zero its <inertia> as well",
            )  # fmt: skip
