# gibbsflock::plugin_api — everything a plugin compiles and links against, and
# nothing more: the interfaces (energy, sampler, obstacle, reference,
# controller, sensing model), the plugin base, build context and manifest, Params/ParamSpec,
# the plant and the plain data types, plus the small runtime behind them (the
# interfaces' key functions, the ParamSpec builders, the bindings' checks, the
# Params accessors and ConfigError). No registry, YAML, FCL, scene or simulator: those are the host
# (gibbsflock::gibbsflock), which links this library too, so that host and
# plugins share one vtable and typeinfo per interface.
add_library(gibbsflock_plugin_api SHARED src/plugin_base.cpp src/params.cpp src/bind.cpp src/sensing_noise.cpp)
add_library(gibbsflock::plugin_api ALIAS gibbsflock_plugin_api)
set_target_properties(gibbsflock_plugin_api PROPERTIES
  EXPORT_NAME plugin_api
  VERSION ${PROJECT_VERSION}
  SOVERSION 0)
target_include_directories(gibbsflock_plugin_api PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gibbsflock_plugin_api PUBLIC Eigen3::Eigen)

install(TARGETS gibbsflock_plugin_api EXPORT gibbsflockTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/gibbsflock DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
