# gibbsflock_add_contract_tests(NAME name PLUGIN_DIRS dir... [EXAMPLES file...] [ARGS arg...])
#
# Adds a test (ctest) that runs the plugin contract kit, gibbsflock_contract_tests,
# on every plugin whose library lies in one of PLUGIN_DIRS: energies, samplers,
# obstacle sources, controllers and sensing models against their kind's contracts, every plugin's
# parameters through the effective config.yaml. EXAMPLES are YAML files of
# example entries (type -> list of entries) for plugins whose declared defaults
# cannot be built. ARGS go to the executable (--trials N, --seed N,
# --gtest_filter=...). docs/plugins.md, "The contract kit".
function(gibbsflock_add_contract_tests)
  cmake_parse_arguments(ARG "" "NAME" "PLUGIN_DIRS;EXAMPLES;ARGS" ${ARGN})
  if(NOT ARG_NAME OR NOT ARG_PLUGIN_DIRS)
    message(FATAL_ERROR "gibbsflock_add_contract_tests: NAME and PLUGIN_DIRS are required")
  endif()
  if(NOT TARGET gibbsflock::contract_tests)
    message(FATAL_ERROR "gibbsflock_add_contract_tests: the contract kit was not built with this gibbsflock "
                        "(it needs GoogleTest when gibbsflock is built)")
  endif()
  set(args)
  foreach(dir ${ARG_PLUGIN_DIRS})
    list(APPEND args --plugin-path ${dir})
  endforeach()
  foreach(file ${ARG_EXAMPLES})
    get_filename_component(file ${file} ABSOLUTE)
    list(APPEND args --examples ${file})
  endforeach()
  add_test(NAME ${ARG_NAME} COMMAND $<TARGET_FILE:gibbsflock::contract_tests> ${args} ${ARG_ARGS})
endfunction()

# gibbsflock_add_plugin_test(NAME SOURCES file... [PLUGIN_DIRS dir...] [LIBS lib...])
#
# A GoogleTest executable NAME of the SOURCES, linked with the test kit (gibbsflock::testing:
# make<I>(yaml), the input builders, the allocation counter, the contract checks) and
# GoogleTest's main, added as one ctest test. Its plugins come from PLUGIN_DIRS (default: the
# project's plugin folder, GIBBSFLOCK_PLUGIN_BUILD_DIR), then the installed gibbsflock's (for
# the shipped plugins a test builds beside its own), through GIBBSFLOCK_PLUGIN_PATH. Call it
# after the project's gibbsflock_add_plugin calls: the test then depends on those plugins.
# docs/plugins.md, "Testing a plugin".
function(gibbsflock_add_plugin_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PLUGIN_DIRS;LIBS" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "gibbsflock_add_plugin_test(${name}): SOURCES is required")
  endif()
  if(NOT TARGET gibbsflock::testing)
    message(FATAL_ERROR "gibbsflock_add_plugin_test: the test kit was not built with this gibbsflock "
                        "(it needs GoogleTest when gibbsflock is built)")
  endif()
  if(NOT ARG_PLUGIN_DIRS)
    set(ARG_PLUGIN_DIRS ${GIBBSFLOCK_PLUGIN_BUILD_DIR})
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE gibbsflock::testing GTest::gtest GTest::gtest_main ${ARG_LIBS})
  get_property(plugins GLOBAL PROPERTY GIBBSFLOCK_PLUGIN_TARGETS)
  if(plugins)
    add_dependencies(${name} ${plugins})
  endif()
  set(path ${ARG_PLUGIN_DIRS})
  if(GIBBSFLOCK_INSTALLED_PLUGIN_DIR)
    list(APPEND path ${GIBBSFLOCK_INSTALLED_PLUGIN_DIR})
  endif()
  string(REPLACE ";" ":" path "${path}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "GIBBSFLOCK_PLUGIN_PATH=${path}")
endfunction()
