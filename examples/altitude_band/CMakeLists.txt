# An energy plugin built outside the gibbsflock tree, against the installed package.
cmake_minimum_required(VERSION 3.22)
project(altitude_band LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(gibbsflock REQUIRED)
# gibbsflock_add_plugin builds lib gibbsflock_<name>.so with hidden visibility,
# linking gibbsflock::plugin_api and gibbsflock::sdk (never the host library).
set(GIBBSFLOCK_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/plugins)
gibbsflock_add_plugin(altitude_band altitude_band.cpp)

# `ctest` runs the plugin contract kit on this folder's plugins: every contract of
# their kind, and their parameters through config.yaml (docs/plugins.md, "Testing a
# plugin"). The kit ships with gibbsflock when it was built with GoogleTest.
enable_testing()
if(COMMAND gibbsflock_add_contract_tests)
  gibbsflock_add_contract_tests(NAME altitude_band_contracts PLUGIN_DIRS ${GIBBSFLOCK_PLUGIN_BUILD_DIR})
  # The plugin's own tests: a GoogleTest executable linked with the test kit (make<Energy>(yaml),
  # the input builders, the allocation counter), run with this project's plugins.
  gibbsflock_add_plugin_test(test_altitude_band SOURCES test_altitude_band.cpp)
endif()
