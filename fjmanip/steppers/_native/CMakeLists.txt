# fjmanip's optional compiled core (fjmanip.steppers._core): the plant stepper and the closed
# loop behind typed nanobind bindings (module.cpp). Built by setup.py through Pinocchio's
# own CMake package (the libpinocchio[build] wheel of the build environment), which supplies
# the include paths and the compile definitions Pinocchio needs (pinocchio::pinocchio_headers),
# and nanobind's (the nanobind wheel: nanobind_DIR from `python -m nanobind --cmake_dir`).
cmake_minimum_required(VERSION 3.22)
project(fjmanip_native LANGUAGES CXX)

set(FJMANIP_PINOCCHIO_MAJOR "4" CACHE STRING "Pinocchio major version the runtime uses")

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(nanobind CONFIG REQUIRED)
find_package(pinocchio ${FJMANIP_PINOCCHIO_MAJOR} CONFIG REQUIRED)
if(NOT pinocchio_VERSION MATCHES "^${FJMANIP_PINOCCHIO_MAJOR}\\.")
  message(FATAL_ERROR "Pinocchio ${pinocchio_VERSION}: the runtime needs major ${FJMANIP_PINOCCHIO_MAJOR}")
endif()
message(STATUS "fjmanip: compiling against Pinocchio ${pinocchio_VERSION}")

# Pinocchio's algorithms are instantiated once, in their own units (algorithms.hpp), which
# compile beside the bindings on the other cores
nanobind_add_module(_core NB_STATIC module.cpp algorithms_dynamics.cpp
                    algorithms_kinematics.cpp)
target_link_libraries(_core PRIVATE pinocchio::pinocchio_headers)
target_compile_features(_core PRIVATE cxx_std_17)
target_compile_options(_core PRIVATE -O3 -g0)
target_compile_definitions(_core PRIVATE NDEBUG)
