# The Python module `gibbsflock` (python/README.md, docs/python.md): the package
# gibbsflock (gibbsflock/__init__.py), its compiled core gibbsflock._core
# (pybind11) and its plugins folder (the `external` controller). In the build
# tree the package is ${CMAKE_BINARY_DIR}/python/gibbsflock: PYTHONPATH=build/python.
set(package_dir ${CMAKE_BINARY_DIR}/python/gibbsflock)

pybind11_add_module(gibbsflock_python MODULE NO_EXTRAS
  src/module.cpp
  src/scene.cpp
  src/run.cpp
  src/simulation.cpp)
target_link_libraries(gibbsflock_python PRIVATE gibbsflock::gibbsflock)
set_target_properties(gibbsflock_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir})
configure_file(gibbsflock/__init__.py ${package_dir}/__init__.py COPYONLY)

# Plugins that only make sense from Python live in the package, where the command line does not look.
# (The `python` energy uses the interpreter of the process that loads it: it does not link libpython.)
gibbsflock_add_plugin(external plugins/external.cpp OUTPUT_DIR ${package_dir}/plugins)
gibbsflock_add_plugin(python_energy plugins/python_energy.cpp OUTPUT_DIR ${package_dir}/plugins LIBS pybind11::module)
set(package_plugins gibbsflock_external gibbsflock_python_energy)
add_custom_target(gibbsflock_python_package ALL DEPENDS gibbsflock_python ${package_plugins})

# Installed beside the package's Python: Debian's /usr/bin/python3 reads lib/python3/dist-packages
# under /usr and lib/python3.X/dist-packages under /usr/local (or any other prefix: PYTHONPATH).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(python_default_dir lib/python3/dist-packages)
else()
  set(python_default_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
endif()
set(GIBBSFLOCK_PYTHON_INSTALL_DIR ${python_default_dir} CACHE STRING
  "where the Python package gibbsflock is installed, relative to the prefix")
set(install_package ${GIBBSFLOCK_PYTHON_INSTALL_DIR}/gibbsflock)
file(RELATIVE_PATH package_to_lib ${CMAKE_INSTALL_PREFIX}/${install_package} ${CMAKE_INSTALL_FULL_LIBDIR})
# A relocated install finds its plugins from the package, as the command line from its executable.
file(RELATIVE_PATH package_to_plugins ${CMAKE_INSTALL_PREFIX}/${install_package} ${GIBBSFLOCK_PLUGIN_INSTALL_DIR})
target_compile_definitions(gibbsflock_python PRIVATE
  GIBBSFLOCK_PACKAGE_TO_PLUGINS="${package_to_plugins}"
  GIBBSFLOCK_BUILD_ROOT="${CMAKE_BINARY_DIR}"
  GIBBSFLOCK_BUILD_PLUGIN_DIR="${GIBBSFLOCK_PLUGIN_BUILD_DIR}")
set_target_properties(gibbsflock_python PROPERTIES INSTALL_RPATH "$ORIGIN/${package_to_lib}")
set_target_properties(${package_plugins} PROPERTIES INSTALL_RPATH "$ORIGIN/../${package_to_lib}")
install(TARGETS gibbsflock_python LIBRARY DESTINATION ${install_package})
install(FILES gibbsflock/__init__.py DESTINATION ${install_package})
install(TARGETS ${package_plugins} LIBRARY DESTINATION ${install_package}/plugins)

# The pytest files (python/tests/test_*.py), one ctest test each, with Debian's Python.
if(GIBBSFLOCK_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE python_test_deps
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT python_test_deps EQUAL 0)
    message(STATUS "gibbsflock: Python module tests off (${Python_EXECUTABLE} cannot import pytest and numpy: "
                   "apt-get install python3-pytest python3-numpy)")
    return()
  endif()
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test ${python_tests})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python_${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_${name} PROPERTIES TIMEOUT 900 ENVIRONMENT
      "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${CMAKE_BINARY_DIR}/python;GIBBSFLOCK_PLUGIN_PATH=${GIBBSFLOCK_PLUGIN_BUILD_DIR};GIBBSFLOCK_CLI=$<TARGET_FILE:gibbsflock_cli>;GIBBSFLOCK_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
