# gibbsflock_cli_commands(TARGET lib SOURCES src... [LINK lib...] FUNCTION ns::register_cli_commands):
# the static library `lib`, built from SOURCES against gibbsflock_cli_support and the LINK
# libraries, brings subcommands of the gibbsflock command line, registered by
# `void ns::register_cli_commands(gibbsflock::cli::CommandList&)`
# (framework/cli/include/gibbsflock/cli/command.hpp). framework/cli/CMakeLists.txt
# links every declared library into `gibbsflock` and generates the call of every
# declared function: a folder declares its commands, and no folder touches
# another's target.
function(gibbsflock_cli_commands)
  cmake_parse_arguments(ARG "" "TARGET;FUNCTION" "SOURCES;LINK" ${ARGN})
  if(NOT ARG_TARGET OR NOT ARG_SOURCES OR NOT ARG_FUNCTION
     OR NOT ARG_FUNCTION MATCHES "^[A-Za-z_][A-Za-z0-9_:]*::[A-Za-z_][A-Za-z0-9_]*$")
    message(FATAL_ERROR "gibbsflock_cli_commands(TARGET lib SOURCES src... [LINK lib...] FUNCTION namespace::function)")
  endif()
  add_library(${ARG_TARGET} STATIC ${ARG_SOURCES})
  target_link_libraries(${ARG_TARGET} PRIVATE ${ARG_LINK} gibbsflock_cli_support)
  set_property(GLOBAL APPEND PROPERTY GIBBSFLOCK_CLI_COMMAND_TARGETS ${ARG_TARGET})
  set_property(GLOBAL APPEND PROPERTY GIBBSFLOCK_CLI_COMMAND_FUNCTIONS ${ARG_FUNCTION})
endfunction()
