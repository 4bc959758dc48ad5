"""Build of fjmanip's optional compiled stepper; all other metadata is in pyproject.toml.

The extension compiles Pinocchio's header-only ABA (headers from the ``libpinocchio``,
``cmeel-boost`` and ``cmeel-eigen`` wheels of the build environment) into a small C
library that ``fjmanip.steppers.native`` loads with ctypes. Its build is optional: without a C++
compiler, or without the headers, fjmanip installs and runs on the NumPy stepper.
"""

from __future__ import annotations

import sys
from pathlib import Path

from setuptools import Extension, setup


def _header_dirs() -> list[str]:
    """Pinocchio/Boost and Eigen include directories of the cmeel wheels on sys.path."""
    dirs: list[str] = []
    for entry in sys.path:
        inc = Path(entry) / "cmeel.prefix" / "include"
        if (inc / "pinocchio").is_dir() and str(inc) not in dirs:
            dirs.append(str(inc))
        if (inc / "eigen3" / "Eigen").is_dir() and str(inc / "eigen3") not in dirs:
            dirs.append(str(inc / "eigen3"))
    return dirs


def _extensions() -> list[Extension]:
    dirs = _header_dirs()
    if not any(Path(d, "pinocchio").is_dir() for d in dirs) or not any(
        Path(d, "Eigen").is_dir() for d in dirs
    ):
        print("fjmanip: Pinocchio or Eigen headers not found; skipping the compiled stepper")
        return []
    return [
        Extension(
            "fjmanip.steppers._native_stepper",
            sources=["fjmanip/steppers/_native/stepper.cpp", "fjmanip/steppers/_native/loop.cpp"],
            depends=["fjmanip/steppers/_native/plant.hpp"],
            include_dirs=dirs,
            define_macros=[
                ("NDEBUG", None),
                # the Boost.MPL limits Pinocchio's joint variant needs (its CMake config)
                ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
                ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
                ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
                ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
            ],
            extra_compile_args=["-std=c++17", "-O3", "-g0"],
            language="c++",
            optional=True,
        )
    ]


setup(ext_modules=_extensions())
