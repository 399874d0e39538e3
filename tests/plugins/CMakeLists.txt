# Test-only plugin libraries, kept out of the normal plugin folder so that a
# run never loads them: a wrong ABI version, a duplicate type, a library
# without the manifest symbol, and faulty plugins for the fault tests.
set(test_plugin_dir ${CMAKE_BINARY_DIR}/lib/gibbsflock/test_plugins)
file(GLOB test_plugin_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(test_plugin_targets)
foreach(src ${test_plugin_sources})
  get_filename_component(name ${src} NAME_WE)
  gibbsflock_add_plugin(${name} ${src} OUTPUT_DIR ${test_plugin_dir})
  list(APPEND test_plugin_targets gibbsflock_${name})
endforeach()
add_custom_target(gibbsflock_test_plugins DEPENDS ${test_plugin_targets})
