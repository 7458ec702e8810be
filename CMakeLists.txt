# redik._native, the compiled core, built by `pip install .` through scikit-build-core.
#
# It is built on the field's own libraries, found where their wheels put them: Eigen's headers
# (cmeel-eigen), Pinocchio's headers (libpinocchio; its templates are instantiated here, so no
# Pinocchio library is linked), coal (libcoal, linked) and Boost.Serialization (cmeel-boost, linked,
# for the model that Python hands over as text). `import redik` checks that the coal found then is the
# one installed. The type stubs are written from the built module by nanobind.stubgen.
cmake_minimum_required(VERSION 3.18...3.31)
project(redik_native LANGUAGES NONE)

# Name what is missing rather than leave CMake's raw error when no C++ compiler works.
include(CheckLanguage)
check_language(CXX)
if(NOT CMAKE_CXX_COMPILER)
  message(FATAL_ERROR "redik's compiled core needs a C++17 compiler (gcc >= 8 or clang >= 7), and none was "
                      "found: install one (Debian: apt-get install g++), or install a prebuilt wheel of redik.")
endif()
enable_language(CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
include(CheckCXXSourceCompiles)
check_cxx_source_compiles("#include <optional>\nint main() { std::optional<int> x = 1; return *x - 1; }" REDIK_HAS_CXX17)
if(NOT REDIK_HAS_CXX17)
  message(FATAL_ERROR "redik needs a C++17 compiler (gcc >= 8 or clang >= 7); ${CMAKE_CXX_COMPILER} is not one.")
endif()

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(nanobind CONFIG REQUIRED)

# Where the wheels of the build environment put their prefixes.
function(redik_locate distribution relative variable)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
      "import importlib.metadata as m, pathlib; print(pathlib.Path(m.distribution('${distribution}').locate_file('${relative}')).resolve())"
    OUTPUT_VARIABLE location OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE failed ERROR_QUIET)
  if(failed OR NOT EXISTS "${location}")
    message(FATAL_ERROR "redik's build needs the Python package ${distribution} (it ships ${relative}); "
                        "pip installs it from pyproject.toml's build requirements.")
  endif()
  set(${variable} "${location}" PARENT_SCOPE)
endfunction()
redik_locate(cmeel-eigen "cmeel.prefix/include/eigen3" EIGEN_INCLUDE)
redik_locate(libpinocchio "cmeel.prefix" PINOCCHIO_PREFIX)
redik_locate(libcoal "cmeel.prefix" COAL_PREFIX)
redik_locate(cmeel-boost "cmeel.prefix" BOOST_PREFIX)

set(ROOMS
  native/model/robot.cpp native/model/kinematics.cpp native/model/dynamics.cpp native/model/lie.cpp native/model/bind.cpp
  native/resolve/linalg.cpp native/resolve/methods.cpp native/resolve/constrain.cpp
  native/resolve/resolution.cpp native/resolve/bind.cpp
  native/collision/world.cpp native/collision/shapes.cpp native/collision/bind.cpp
  native/tasks/task.cpp native/tasks/clearance.cpp native/tasks/point.cpp native/tasks/pose.cpp native/tasks/dynamics.cpp
  native/tasks/joints.cpp native/tasks/bind.cpp
  native/limits/limit.cpp native/limits/joints.cpp native/limits/collisions.cpp native/limits/bind.cpp
  native/solvers/stack.cpp native/solvers/runs.cpp native/solvers/batch.cpp native/solvers/bind.cpp
  native/solvers/reach.cpp native/solvers/bind_ik.cpp
  native/trajectory/trajectory.cpp native/trajectory/bind.cpp
  native/solvers/controller.cpp native/solvers/bind_track.cpp)
nanobind_add_module(_native NOMINSIZE native/module.cpp ${ROOMS})
target_include_directories(_native SYSTEM PRIVATE
  "${EIGEN_INCLUDE}" "${PINOCCHIO_PREFIX}/include" "${COAL_PREFIX}/include" "${BOOST_PREFIX}/include")
# What Pinocchio's CMake config would set (pinocchioTargets.cmake): its Boost.MPL and Fusion sizes.
target_compile_definitions(_native PRIVATE
  BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
  BOOST_FUSION_INVOKE_MAX_ARITY=12)
# What coal's CMake config sets (coalTargets.cmake), so that its classes have the layout libcoal has.
target_compile_definitions(_native PRIVATE
  COAL_BACKWARD_COMPATIBILITY_WITH_HPP_FCL COAL_HAS_OCTOMAP COAL_HAVE_OCTOMAP
  OCTOMAP_MAJOR_VERSION=1 OCTOMAP_MINOR_VERSION=10 OCTOMAP_PATCH_VERSION=0)
# Plain IEEE arithmetic in the written order: no FMA contraction, no fast-math, so that a step is the
# same to the bit on every machine and compiler.
target_compile_options(_native PRIVATE -O2 -ffp-contract=off)
find_library(BOOST_SERIALIZATION boost_serialization PATHS "${BOOST_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)
find_library(COAL coal PATHS "${COAL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)
target_link_libraries(_native PRIVATE "${BOOST_SERIALIZATION}" "${COAL}")
# Installed beside pin's wheels: site-packages/redik/ next to site-packages/cmeel.prefix/lib.
set_target_properties(_native PROPERTIES
  BUILD_RPATH "${BOOST_PREFIX}/lib;${COAL_PREFIX}/lib"
  INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")

install(TARGETS _native LIBRARY DESTINATION redik)

# The stubs, the bindings' own signatures and docstrings (native/stubgen.py), installed beside the module.
add_custom_command(TARGET _native POST_BUILD
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/native/stubgen.py" "$<TARGET_FILE:_native>"
          "${CMAKE_CURRENT_BINARY_DIR}/stubs"
  COMMENT "Writing the stubs of redik._native with nanobind.stubgen" VERBATIM)
install(DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/stubs/_native" DESTINATION redik)
