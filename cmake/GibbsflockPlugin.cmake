# gibbsflock_add_plugin(NAME src.cpp [LIBS ...]): one plugin, one shared module,
# hidden visibility so that only the manifest symbol is exported. Every plugin
# links the plugin API (interfaces, Params; libgibbsflock_plugin_api.so) and the
# plugin SDK (shapes, mean field; static), never the host library.
#
# `cmake --install` puts the plugin in GIBBSFLOCK_PLUGIN_INSTALL_DESTINATION, a folder relative
# to the install prefix (so `--prefix` is honoured): by default <libdir>/gibbsflock/plugins with the
# library folder name of the gibbsflock it was built against, where that gibbsflock looks for
# plugins beside its executable; a project without GNUInstallDirs gets the same folder.
if(NOT DEFINED GIBBSFLOCK_PLUGIN_INSTALL_DESTINATION)
  if(DEFINED GIBBSFLOCK_HOST_LIBDIR)  # set by gibbsflockConfig.cmake
    set(GIBBSFLOCK_PLUGIN_INSTALL_DESTINATION ${GIBBSFLOCK_HOST_LIBDIR}/gibbsflock/plugins)
  elseif(CMAKE_INSTALL_LIBDIR)
    set(GIBBSFLOCK_PLUGIN_INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/gibbsflock/plugins)
  else()
    set(GIBBSFLOCK_PLUGIN_INSTALL_DESTINATION lib/gibbsflock/plugins)
  endif()
endif()

function(gibbsflock_add_plugin name)
  cmake_parse_arguments(ARG "" "OUTPUT_DIR" "LIBS" ${ARGN})
  set(target gibbsflock_${name})
  add_library(${target} MODULE ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${target} PRIVATE gibbsflock::plugin_api gibbsflock::sdk ${ARG_LIBS})
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR ${GIBBSFLOCK_PLUGIN_BUILD_DIR})
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    INSTALL_RPATH "$ORIGIN/../..")
  if(NOT ARG_OUTPUT_DIR STREQUAL GIBBSFLOCK_PLUGIN_BUILD_DIR)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY GIBBSFLOCK_PLUGIN_TARGETS ${target})
  install(TARGETS ${target} LIBRARY DESTINATION ${GIBBSFLOCK_PLUGIN_INSTALL_DESTINATION})
endfunction()
