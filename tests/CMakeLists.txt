# One GoogleTest executable per test file (tests/**/test_*.cpp), all linked to
# the test support library, which loads plugins from the build tree.
include(GoogleTest)
add_library(gibbsflock_test_support STATIC support/plugin_test.cpp)
target_include_directories(gibbsflock_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# fcl: the geometry tests cross-check the SDK's shapes against FCL (gibbsflock/fcl_shapes.hpp).
target_link_libraries(gibbsflock_test_support PUBLIC gibbsflock gibbsflock::sdk gibbsflock::testing GTest::gtest yaml-cpp fcl)
target_compile_definitions(gibbsflock_test_support PUBLIC
  GIBBSFLOCK_TEST_PLUGIN_DIR="${GIBBSFLOCK_PLUGIN_BUILD_DIR}"
  GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR="${CMAKE_BINARY_DIR}/lib/gibbsflock/test_plugins"
  GIBBSFLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GIBBSFLOCK_BINARY_DIR="${CMAKE_BINARY_DIR}"
  GIBBSFLOCK_CLI="$<TARGET_FILE:gibbsflock_cli>")

add_subdirectory(plugins)

# Sanitizer builds run several times slower; give them room instead of flaky timeouts.
if(GIBBSFLOCK_SANITIZE)
  set(gibbsflock_test_timeout 2400)
else()
  set(gibbsflock_test_timeout 600)
endif()

get_property(all_plugins GLOBAL PROPERTY GIBBSFLOCK_PLUGIN_TARGETS)
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The distributed tests (tests/distributed) need the DDS build, the tuning tests (tests/tuning) the tuning build.
if(NOT GIBBSFLOCK_DDS)
  list(FILTER test_sources EXCLUDE REGEX "/distributed/")
endif()
if(NOT GIBBSFLOCK_TUNING)
  list(FILTER test_sources EXCLUDE REGEX "/tuning/")
endif()
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gibbsflock_test_support GTest::gtest_main)
  add_dependencies(${name} gibbsflock_cli ${all_plugins} gibbsflock_test_plugins)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT ${gibbsflock_test_timeout})
endforeach()

# The inter_robot kernel test compiles the plugin's kernel header: with the
# plugin's flags (plugins/energies/CMakeLists.txt), so that it checks the
# vectorised builds that ship.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/energies/test_inter_robot.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")

# The distributed tests read metrics.json.
if(GIBBSFLOCK_DDS)
  file(GLOB dds_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/distributed/test_*.cpp)
  foreach(src ${dds_test_sources})
    get_filename_component(name ${src} NAME_WE)
    target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  endforeach()
endif()

# The projects below build executables against an installed copy of this tree. In a sanitizer or
# fuzzer build that copy is instrumented, and an outside project linking it would need the same
# runtime flags: they run in the plain build (scripts/test), not under scripts/sanitize.
if(NOT (GIBBSFLOCK_SANITIZE OR GIBBSFLOCK_FUZZ))
  # The out-of-tree example plugin, built against an installed copy of this tree.
  add_test(NAME out_of_tree_plugin
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/out_of_tree.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(out_of_tree_plugin PROPERTIES TIMEOUT ${gibbsflock_test_timeout})

  # `gibbsflock new energy|sampler`: the projects it writes build against an installed copy, pass
  # their tests and the contract kit, and fly (docs/plugins.md, "Tutorial").
  add_test(NAME scaffold_projects
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/scaffold.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(scaffold_projects PROPERTIES TIMEOUT ${gibbsflock_test_timeout})

  # The Debian package (cmake/GibbsflockPackage.cmake): built with cpack, unpacked into a fresh
  # root, it flies doors with nothing of this tree (README.md, "A Debian package").
  find_program(GIBBSFLOCK_DPKG_SHLIBDEPS dpkg-shlibdeps)
  if(GIBBSFLOCK_DPKG_SHLIBDEPS)
    add_test(NAME debian_package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/debian_package.sh ${CMAKE_BINARY_DIR})
    set_tests_properties(debian_package PROPERTIES TIMEOUT ${gibbsflock_test_timeout})
  endif()
else()
  message(STATUS "gibbsflock: out_of_tree_plugin, scaffold_projects and debian_package off (an instrumented build)")
endif()

# Layering: the plugin API's headers compile with only its and Eigen's include
# folders and open no FCL, yaml-cpp, host or SDK header; plugins link the plugin
# API and not the host.
add_test(NAME plugin_api_headers
  COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER}
          -DHEADERS=${PROJECT_SOURCE_DIR}/framework/plugin_api/include
          "-DINCLUDES=${PROJECT_SOURCE_DIR}/framework/plugin_api/include|$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,|>"
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/plugin_api_headers
          -P ${CMAKE_CURRENT_SOURCE_DIR}/host/plugin_api_headers.cmake)
find_program(GIBBSFLOCK_READELF NAMES readelf ${CMAKE_READELF})
add_test(NAME plugin_links
  COMMAND ${CMAKE_COMMAND} -DREADELF=${GIBBSFLOCK_READELF}
          "-DDIRS=${GIBBSFLOCK_PLUGIN_BUILD_DIR}|${CMAKE_BINARY_DIR}/lib/gibbsflock/test_plugins"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/host/plugin_links.cmake)

# The plugin contract kit (testing/) over every shipped plugin: one ctest test per
# plugin entry and contract, discovered when ctest runs (the plugins must be built).
# The kit's suites built with this tree's plugin folder and examples as defaults
# (test discovery runs an executable without arguments); tests/contract/examples.yaml
# gives the entries of plugins with required parameters, and other modes.
add_executable(test_contract_shipped ${PROJECT_SOURCE_DIR}/testing/suites/contract_tests.cpp)
target_link_libraries(test_contract_shipped PRIVATE gibbsflock::testing GTest::gtest)
target_compile_definitions(test_contract_shipped PRIVATE
  GIBBSFLOCK_CONTRACT_PLUGIN_DIR="${GIBBSFLOCK_PLUGIN_BUILD_DIR}"
  GIBBSFLOCK_CONTRACT_EXAMPLES="${CMAKE_CURRENT_SOURCE_DIR}/contract/examples.yaml")
add_dependencies(test_contract_shipped ${all_plugins})
gtest_discover_tests(test_contract_shipped DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
  PROPERTIES TIMEOUT ${gibbsflock_test_timeout})

# The kit's self-test runs the contract executable on the broken test plugins.
target_compile_definitions(test_contract_kit PRIVATE GIBBSFLOCK_CONTRACT_TESTS="$<TARGET_FILE:gibbsflock_contract_tests>")
add_dependencies(test_contract_kit gibbsflock_contract_tests)

# The figure script on a short run, a comparison and a sweep.
add_test(NAME figures COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/test_figures.sh $<TARGET_FILE:gibbsflock_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(figures PROPERTIES TIMEOUT ${gibbsflock_test_timeout})

# A build without tuning or without DDS: the missing commands say so (exit 2).
foreach(part tuning dds)
  string(TOUPPER ${part} option)
  if(NOT GIBBSFLOCK_${option})
    add_test(NAME cli_without_${part}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/absent_commands.sh $<TARGET_FILE:gibbsflock_cli> ${PROJECT_SOURCE_DIR} ${part})
  endif()
endforeach()

# SIGINT/SIGTERM, a full disk and a recording that cannot fit (docs/results.md).
add_test(NAME honest_ends COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/honest_ends.sh $<TARGET_FILE:gibbsflock_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(honest_ends PROPERTIES TIMEOUT ${gibbsflock_test_timeout} SKIP_RETURN_CODE 77)

# The bad-input catalogue (tests/bad_inputs/*.yaml).
add_test(NAME bad_input_catalogue
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/run_catalogue.py $<TARGET_FILE:gibbsflock_cli>
          ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs ${CMAKE_BINARY_DIR}/lib/gibbsflock/test_plugins ${PROJECT_SOURCE_DIR})
set_tests_properties(bad_input_catalogue PROPERTIES TIMEOUT ${gibbsflock_test_timeout})

# The tuning library's tests (tests/tuning/test_*.cpp) link it.
if(GIBBSFLOCK_TUNING)
  file(GLOB tuning_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tuning/test_*.cpp)
  foreach(src ${tuning_test_sources})
    get_filename_component(name ${src} NAME_WE)
    target_link_libraries(${name} PRIVATE gibbsflock_tuning)
  endforeach()
endif()
