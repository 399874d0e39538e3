# The plugin SDK: code plugins share but the host never uses — box and
# cylinder shapes, polylines, the mean-field solver, the clique cache and model, the safety
# filter, the control grid (src/README.md). A static library with hidden visibility, so each
# plugin keeps its one exported symbol. It links the plugin API only (not the host); its one FCL
# header, fcl_shapes.hpp, is header-only and asks its user to link fcl.
add_library(gibbsflock_sdk STATIC src/clique_cache.cpp src/clique_model.cpp src/control_grid.cpp src/geometry.cpp
  src/mean_field.cpp src/memory_budget.cpp src/safety_filter.cpp)
add_library(gibbsflock::sdk ALIAS gibbsflock_sdk)
set_target_properties(gibbsflock_sdk PROPERTIES
  EXPORT_NAME sdk
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(gibbsflock_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gibbsflock_sdk PUBLIC gibbsflock::plugin_api Threads::Threads)
install(TARGETS gibbsflock_sdk EXPORT gibbsflockTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/gibbsflock DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
