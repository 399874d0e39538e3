cmake_minimum_required(VERSION 3.22)
project(gibbsflock VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# No -march=native and no -ffast-math: results must be identical across machines.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(GIBBSFLOCK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GIBBSFLOCK_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(GIBBSFLOCK_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer (+ leak checking)" OFF)
option(GIBBSFLOCK_FUZZ "Build the libFuzzer targets (clang; instruments everything for coverage)" OFF)

if(GIBBSFLOCK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GIBBSFLOCK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GIBBSFLOCK_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

include(GNUInstallDirs)
# Installed binaries find libgibbsflock relative to themselves.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

set(GIBBSFLOCK_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/lib/gibbsflock/plugins)
set(GIBBSFLOCK_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_FULL_LIBDIR}/gibbsflock/plugins)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(cmake/GibbsflockPlugin.cmake)
include(cmake/GibbsflockCli.cmake)
include(cmake/GibbsflockOptions.cmake)
include(cmake/GibbsflockContractTests.cmake)

add_subdirectory(framework)

# The distributed mode (framework/dds): on when Cyclone DDS (cyclonedds-dev) and
# its IDL compiler (cyclonedds-tools) are found.
find_package(CycloneDDS CONFIG QUIET)
find_program(GIBBSFLOCK_IDLC idlc)
gibbsflock_found_option(GIBBSFLOCK_DDS
  DOC "Build the distributed mode over Cyclone DDS (gibbsflock sim/node/launch --transport dds)"
  FOUND CycloneDDS_FOUND GIBBSFLOCK_IDLC
  NEEDS "Cyclone DDS and idlc: apt-get install cyclonedds-dev cyclonedds-tools"
  ON_STATUS "distributed mode over Cyclone DDS ${CycloneDDS_VERSION}"
  OFF_STATUS "distributed mode off (Cyclone DDS not found or GIBBSFLOCK_DDS=OFF)")
if(GIBBSFLOCK_DDS)
  enable_language(C)
  add_subdirectory(framework/dds)
endif()
add_subdirectory(plugins)

# Offline gain tuning (tuning/, `gibbsflock tune`): on when NLopt (libnlopt-dev)
# and Ceres (libceres-dev) are found.
find_package(NLopt 2.7 QUIET)
find_package(Ceres 2.1 QUIET)
gibbsflock_found_option(GIBBSFLOCK_TUNING
  DOC "Build offline gain tuning over NLopt and Ceres (gibbsflock tune, compare --tuned)"
  FOUND NLopt_FOUND Ceres_FOUND
  NEEDS "NLopt >= 2.7 and Ceres >= 2.1: apt-get install libnlopt-dev libceres-dev"
  ON_STATUS "tuning over NLopt ${NLopt_VERSION} and Ceres ${Ceres_VERSION}"
  OFF_STATUS "tuning off (NLopt or Ceres not found, or GIBBSFLOCK_TUNING=OFF): no `gibbsflock tune`; \
apt-get install libnlopt-dev libceres-dev and configure with -DGIBBSFLOCK_TUNING=ON")
if(GIBBSFLOCK_TUNING)
  add_subdirectory(tuning)
endif()
add_subdirectory(planners)

# The command line, after every library that brings commands (cmake/GibbsflockCli.cmake).
add_subdirectory(framework/cli)

# What a run needs: the command line and every plugin (scripts/demo builds this).
get_property(gibbsflock_all_plugins GLOBAL PROPERTY GIBBSFLOCK_PLUGIN_TARGETS)
add_custom_target(gibbsflock_runtime DEPENDS gibbsflock_cli ${gibbsflock_all_plugins})

if(GIBBSFLOCK_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The plugin contract kit (testing/) needs GoogleTest; it is built and installed whenever GoogleTest is found.
if(GIBBSFLOCK_BUILD_TESTS)
  enable_testing()
  find_package(GTest 1.12 REQUIRED)
else()
  find_package(GTest 1.12 QUIET)
endif()
if(GTest_FOUND)
  add_subdirectory(testing)
endif()
if(GIBBSFLOCK_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(GIBBSFLOCK_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# The Python module (python/): on when pybind11 (pybind11-dev) and the development files of
# Debian's /usr/bin/python3 (python3-dev) are found; never under the sanitizers or the fuzzers
# (an instrumented module cannot be loaded into an uninstrumented interpreter).
# Debian's interpreter, not whichever python3 comes first on PATH (-DPython_EXECUTABLE=... is honoured too).
if(DEFINED CACHE{Python_EXECUTABLE})
  set(gibbsflock_python_default $CACHE{Python_EXECUTABLE})
else()
  set(gibbsflock_python_default /usr/bin/python3)
endif()
set(GIBBSFLOCK_PYTHON_EXECUTABLE ${gibbsflock_python_default} CACHE FILEPATH "the Python the module is built for")
set(gibbsflock_python_why "")
if(GIBBSFLOCK_SANITIZE OR GIBBSFLOCK_FUZZ)
  set(gibbsflock_python_why "a sanitizer or fuzzer build")
else()
  set(Python_EXECUTABLE ${GIBBSFLOCK_PYTHON_EXECUTABLE})
  find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
  if(NOT Python_Development.Module_FOUND)
    set(gibbsflock_python_why "no development files for ${GIBBSFLOCK_PYTHON_EXECUTABLE}: apt-get install python3-dev")
  else()
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG QUIET)
    if(NOT pybind11_FOUND)
      set(gibbsflock_python_why "pybind11 not found: apt-get install pybind11-dev")
    endif()
  endif()
endif()
if(gibbsflock_python_why STREQUAL "")
  set(gibbsflock_python_found ON)
  set(gibbsflock_python_off_reason "GIBBSFLOCK_PYTHON=OFF")
else()
  set(gibbsflock_python_found OFF)
  set(gibbsflock_python_off_reason ${gibbsflock_python_why})
endif()
gibbsflock_found_option(GIBBSFLOCK_PYTHON
  DOC "Build the Python module gibbsflock (python/) for ${GIBBSFLOCK_PYTHON_EXECUTABLE}"
  FOUND gibbsflock_python_found
  NEEDS "pybind11 and the Python development files, in a build without sanitizers: ${gibbsflock_python_why}"
  ON_STATUS "Python module for ${Python_EXECUTABLE} ${Python_VERSION} (pybind11 ${pybind11_VERSION})"
  OFF_STATUS "Python module switched off (${gibbsflock_python_off_reason}); everything else builds")
if(GIBBSFLOCK_PYTHON)
  add_subdirectory(python)
endif()

install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gibbsflock/scenarios)
install(PROGRAMS scripts/figures.py DESTINATION ${CMAKE_INSTALL_DATADIR}/gibbsflock/scripts OPTIONAL)

# `cpack -G DEB`: the Debian package (cmake/GibbsflockPackage.cmake).
include(cmake/GibbsflockPackage.cmake)
