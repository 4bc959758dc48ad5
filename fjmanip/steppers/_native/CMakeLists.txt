# fjmanip's optional compiled code: the plant stepper and the closed loop, one module
# loaded with ctypes (no Python ABI). Built by setup.py through Pinocchio's own CMake
# package (the libpinocchio[build] wheel of the build environment), which supplies the
# include paths and the compile definitions Pinocchio needs (pinocchio::pinocchio_headers).
cmake_minimum_required(VERSION 3.22)
project(fjmanip_native LANGUAGES CXX)

set(FJMANIP_MODULE_NAME "_native_stepper" CACHE STRING "file name of the module, no suffix")
set(FJMANIP_MODULE_SUFFIX ".so" CACHE STRING "extension suffix of the module")
set(FJMANIP_PINOCCHIO_MAJOR "4" CACHE STRING "Pinocchio major version the runtime uses")

find_package(pinocchio ${FJMANIP_PINOCCHIO_MAJOR} CONFIG REQUIRED)
if(NOT pinocchio_VERSION MATCHES "^${FJMANIP_PINOCCHIO_MAJOR}\\.")
  message(FATAL_ERROR "Pinocchio ${pinocchio_VERSION}: the runtime needs major ${FJMANIP_PINOCCHIO_MAJOR}")
endif()
message(STATUS "fjmanip: compiling against Pinocchio ${pinocchio_VERSION}")

add_library(fjmanip_native MODULE stepper.cpp loop.cpp)
target_link_libraries(fjmanip_native PRIVATE pinocchio::pinocchio_headers)
target_compile_features(fjmanip_native PRIVATE cxx_std_17)
target_compile_options(fjmanip_native PRIVATE -O3 -g0)
target_compile_definitions(fjmanip_native PRIVATE NDEBUG)
set_target_properties(fjmanip_native PROPERTIES
  PREFIX ""
  OUTPUT_NAME "${FJMANIP_MODULE_NAME}"
  SUFFIX "${FJMANIP_MODULE_SUFFIX}"
  CXX_VISIBILITY_PRESET default)
