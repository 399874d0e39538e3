# gibbsflock_add_contract_tests(NAME name PLUGIN_DIRS dir... [EXAMPLES file...] [ARGS arg...])
#
# Adds a test (ctest) that runs the plugin contract kit, gibbsflock_contract_tests,
# on every plugin whose library lies in one of PLUGIN_DIRS: energies, samplers,
# obstacle sources, controllers and sensing models against their kind's contracts, every plugin's
# parameters through the effective config.yaml. EXAMPLES are YAML files of
# example entries (type -> list of entries) for plugins whose declared defaults
# cannot be built. ARGS go to the executable (--trials N, --seed N,
# --gtest_filter=...). docs/plugins.md, "Testing a plugin: the contract kit".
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
