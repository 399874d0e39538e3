# The gibbsflock command line (README.md here). Added last by the top-level
# CMakeLists.txt: it links every library that declared its commands with
# gibbsflock_cli_commands() (cmake/GibbsflockCli.cmake) and calls their
# registration functions from a generated list.

# The command list and what every subcommand shares; the libraries that bring
# commands (tuning/, framework/dds/) build against it.
add_library(gibbsflock_cli_support STATIC common.cpp command.cpp)
target_include_directories(gibbsflock_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gibbsflock_cli_support PUBLIC gibbsflock CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(gibbsflock_cli_support PRIVATE
  GIBBSFLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GIBBSFLOCK_SHARE_DIR="${CMAKE_INSTALL_FULL_DATADIR}/gibbsflock")

# The generated list: one declaration and one call per registration function.
get_property(gibbsflock_cli_libraries GLOBAL PROPERTY GIBBSFLOCK_CLI_COMMAND_TARGETS)
get_property(gibbsflock_cli_functions GLOBAL PROPERTY GIBBSFLOCK_CLI_COMMAND_FUNCTIONS)
set(GIBBSFLOCK_CLI_DECLARATIONS "")
set(GIBBSFLOCK_CLI_CALLS "")
foreach(fn IN LISTS gibbsflock_cli_functions)
  string(REGEX REPLACE "::[^:]+$" "" ns "${fn}")
  string(REGEX REPLACE "^.*::" "" name "${fn}")
  string(APPEND GIBBSFLOCK_CLI_DECLARATIONS "namespace ${ns} {\nvoid ${name}(gibbsflock::cli::CommandList& list);\n}\n")
  string(APPEND GIBBSFLOCK_CLI_CALLS "  ::${fn}(list);\n")
endforeach()
configure_file(register_commands.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/register_commands.cpp @ONLY)

add_executable(gibbsflock_cli main.cpp run.cpp compare.cpp plan.cpp plugins.cpp validate.cpp experiments.cpp new.cpp
  scaffold.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/register_commands.cpp)
set_target_properties(gibbsflock_cli PROPERTIES OUTPUT_NAME gibbsflock)
target_link_libraries(gibbsflock_cli PRIVATE gibbsflock_cli_support ${gibbsflock_cli_libraries} gibbsflock)
target_compile_definitions(gibbsflock_cli PRIVATE GIBBSFLOCK_VERSION="${PROJECT_VERSION}")
install(TARGETS gibbsflock_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
