# The plugin API (interfaces, Params, plant; what plugins link): plugin_api/.
add_subdirectory(plugin_api)

# The host library: plugin registry, configuration (YAML), scene, world (FCL),
# perception, simulator, runs, batches, metrics and recorder. Plugins do not
# link it: they link gibbsflock::plugin_api, which the host links publicly.
add_library(gibbsflock SHARED
  src/config_tree.cpp
  src/validate.cpp
  src/registry.cpp
  src/sha256.cpp
  src/provenance.cpp
  src/plugin_checks.cpp
  src/scene.cpp
  src/world.cpp
  src/scene_runtime.cpp
  src/simulator.cpp
  src/perception.cpp
  src/perception_stage.cpp
  src/command_sources.cpp
  src/control_budget.cpp
  src/results_json.cpp
  src/interrupt.cpp
  src/node.cpp
  src/sensing.cpp
  src/metrics.cpp
  src/recorder.cpp
  src/run.cpp
  src/batch.cpp
  src/worker_pool.cpp
)
add_library(gibbsflock::gibbsflock ALIAS gibbsflock)
add_library(gibbsflock::host ALIAS gibbsflock)
target_include_directories(gibbsflock PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# FCL and yaml-cpp are private: no installed header names them.
target_link_libraries(gibbsflock PUBLIC gibbsflock::plugin_api Eigen3::Eigen Threads::Threads
  PRIVATE fcl yaml-cpp nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(gibbsflock PRIVATE
  GIBBSFLOCK_BUILD_ROOT="${CMAKE_BINARY_DIR}"
  GIBBSFLOCK_BUILD_PLUGIN_DIR="${GIBBSFLOCK_PLUGIN_BUILD_DIR}"
  GIBBSFLOCK_INSTALL_PLUGIN_DIR="${GIBBSFLOCK_PLUGIN_INSTALL_DIR}"
  GIBBSFLOCK_SOURCE_PRESET_DIR="${PROJECT_SOURCE_DIR}/scenarios/controllers"
  GIBBSFLOCK_INSTALL_PRESET_DIR="${CMAKE_INSTALL_FULL_DATADIR}/gibbsflock/scenarios/controllers"
  GIBBSFLOCK_LIBDIR_NAME="${CMAKE_INSTALL_LIBDIR}"
  GIBBSFLOCK_DATADIR_NAME="${CMAKE_INSTALL_DATADIR}"
  GIBBSFLOCK_VERSION="${PROJECT_VERSION}")
set_target_properties(gibbsflock PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

# The command line (framework/cli) is added by the top-level CMakeLists.txt, after the
# libraries that bring commands.

install(TARGETS gibbsflock EXPORT gibbsflockTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/gibbsflock DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT gibbsflockTargets NAMESPACE gibbsflock:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gibbsflock)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/gibbsflockConfig.cmake.in
  ${CMAKE_BINARY_DIR}/gibbsflockConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gibbsflock)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/gibbsflockConfigVersion.cmake COMPATIBILITY ExactVersion)
install(FILES ${CMAKE_BINARY_DIR}/gibbsflockConfig.cmake ${CMAKE_BINARY_DIR}/gibbsflockConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/GibbsflockPlugin.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gibbsflock)
