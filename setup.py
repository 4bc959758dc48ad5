"""Build of fjmanip's optional compiled module; all other metadata is in pyproject.toml.

The module (``fjmanip.steppers._native_stepper``: the plant stepper and the whole closed
loop, loaded with ctypes) is compiled by CMake through Pinocchio's own CMake package:
``find_package(pinocchio)`` in ``fjmanip/steppers/_native/CMakeLists.txt`` finds the
``libpinocchio[build]`` wheel of the build environment (its headers, dependencies and
compile definitions), whose major version is the one the runtime ``pin`` requirement
pins. The build is optional: without a C++ compiler, CMake or Pinocchio's CMake files, it
prints why and fjmanip installs and runs on the NumPy stepper and the Python engine.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

NATIVE = Path("fjmanip") / "steppers" / "_native"
MODULE = "fjmanip.steppers._native_stepper"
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


def build_native(target: Path, build_dir: Path, log=print) -> bool:  # type: ignore[no-untyped-def]
    """Configure and build the module into ``target`` (its full file name); False if skipped."""
    cmake = cmake_executable()
    if cmake is None:
        log("fjmanip: CMake not found; skipping the compiled module")
        return False
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    name = target.name[: -len(suffix)] if target.name.endswith(suffix) else target.stem
    configure = [
        cmake, "-S", str(NATIVE.resolve()), "-B", str(build_dir),
        "-DCMAKE_BUILD_TYPE=Release",
        f"-DCMAKE_PREFIX_PATH={';'.join(cmeel_prefixes())}",
        f"-DCMAKE_LIBRARY_OUTPUT_DIRECTORY={target.parent.resolve()}",
        f"-DFJMANIP_MODULE_NAME={name}", f"-DFJMANIP_MODULE_SUFFIX={suffix}",
        f"-DFJMANIP_PINOCCHIO_MAJOR={PINOCCHIO_MAJOR}",
    ]  # fmt: skip
    jobs = str(max(1, min(4, os.cpu_count() or 1)))
    for step in (configure, [cmake, "--build", str(build_dir), "--parallel", jobs]):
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
