"""Build of fjmanip's optional compiled module; all other metadata is in pyproject.toml.

The module (``fjmanip.steppers._core``: the plant stepper and the whole closed loop behind
typed nanobind bindings) is compiled by CMake through Pinocchio's own CMake package:
``find_package(pinocchio)`` in ``fjmanip/steppers/_native/CMakeLists.txt`` finds the
``libpinocchio[build]`` wheel of the build environment (its headers, dependencies and
compile definitions), whose major version is the one the runtime ``pin`` requirement
pins, and nanobind's (the ``nanobind`` wheel of the build environment). The build is
optional: without a C++ compiler, CMake, nanobind or Pinocchio's CMake files (or with
``FJMANIP_NATIVE=0``), it prints why and fjmanip installs and runs on the NumPy stepper and
the Python engine. ``build_backend.py`` asks for those build requirements only when a
compiler is there to use them.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

NATIVE = Path("fjmanip") / "steppers" / "_native"
MODULE = "fjmanip.steppers._core"
PINOCCHIO_MAJOR = "4"  # the major of both libpinocchio (build) and pin (runtime)


def cmeel_prefixes() -> list[str]:
    """The ``cmeel.prefix`` folders on sys.path (where the cmeel wheels keep CMake files)."""
    out: list[str] = []
    for entry in sys.path:
        p = Path(entry) / "cmeel.prefix"
        if (p / "lib" / "cmake").is_dir() and str(p) not in out:
            out.append(str(p))
    return out


def cmake_executable() -> str | None:
    """CMake from the ``cmake`` wheel of the build environment, else from the PATH."""
    try:
        import cmake  # the PyPI package

        exe = Path(cmake.CMAKE_BIN_DIR) / "cmake"
        if exe.is_file():
            return str(exe)
    except (ImportError, AttributeError):
        pass
    return shutil.which("cmake")


def nanobind_cmake_dir() -> str | None:
    """The CMake package folder of the ``nanobind`` wheel, or None when it is absent."""
    try:
        import nanobind

        return str(nanobind.cmake_dir())
    except (ImportError, AttributeError):
        return None


def build_native(target: Path, build_dir: Path, log=print, jobs: int | None = None) -> bool:  # type: ignore[no-untyped-def]
    """Configure and build the module into ``target`` (its full file name); False if skipped.

    ``jobs`` is the number of units compiled at once (default: the cores, at most 4).
    """
    if os.environ.get("FJMANIP_NATIVE", "").strip().lower() in {"0", "off", "no", "false"}:
        log("fjmanip: FJMANIP_NATIVE=0; skipping the compiled module")
        return False
    cmake = cmake_executable()
    if cmake is None:
        log("fjmanip: CMake not found; skipping the compiled module")
        return False
    nanobind_dir = nanobind_cmake_dir()
    if nanobind_dir is None:
        log("fjmanip: nanobind not found in the build environment; skipping the compiled module")
        return False
    configure = [
        cmake, "-S", str(NATIVE.resolve()), "-B", str(build_dir),
        "-DCMAKE_BUILD_TYPE=Release",
        f"-DCMAKE_PREFIX_PATH={';'.join(cmeel_prefixes())}",
        f"-DCMAKE_LIBRARY_OUTPUT_DIRECTORY={target.parent.resolve()}",
        f"-DPython_EXECUTABLE={sys.executable}", f"-Dnanobind_DIR={nanobind_dir}",
        f"-DFJMANIP_PINOCCHIO_MAJOR={PINOCCHIO_MAJOR}",
    ]  # fmt: skip
    parallel = str(jobs if jobs is not None else max(1, min(4, os.cpu_count() or 1)))
    for step in (configure, [cmake, "--build", str(build_dir), "--parallel", parallel]):
        done = subprocess.run(step, capture_output=True, text=True)
        if done.returncode != 0:
            tail = "\n".join((done.stdout + done.stderr).strip().splitlines()[-15:])
            log(f"fjmanip: building the compiled module failed; skipping it:\n{tail}")
            return False
    return target.is_file()


class CMakeBuild(build_ext):
    """build_ext that hands the compiled module to CMake, and never fails the install."""

    def build_extension(self, ext: Extension) -> None:
        """Build ``ext`` with CMake at the path setuptools expects (in place when editable)."""
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        build_native(target, Path(self.build_temp) / "fjmanip_native")


if __name__ == "__main__":  # how setuptools runs this file; tests import its helpers
    setup(ext_modules=[Extension(MODULE, sources=[])], cmdclass={"build_ext": CMakeBuild})
