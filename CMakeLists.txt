# redik._native, built by `pip install .` through scikit-build-core (see pyproject.toml).
cmake_minimum_required(VERSION 3.18...3.31)
project(redik_native LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(nanobind CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

nanobind_add_module(_native NOMINSIZE native/module.cpp)
# Plain IEEE arithmetic in the written order: no FMA contraction, no fast-math, so that a step is
# the same to the bit on every machine and compiler. tgamma is left to libm rather than folded
# to the exact factorial at compile time: the small-angle series of the log map use libm's value.
target_compile_options(_native PRIVATE -O3 -ffp-contract=off -fno-builtin-tgamma)
target_link_libraries(_native PRIVATE OpenMP::OpenMP_CXX)

install(TARGETS _native LIBRARY DESTINATION redik)
