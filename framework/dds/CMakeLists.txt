# The distributed mode over Eclipse Cyclone DDS (docs/distributed.md): the
# messages (IDL compiled by idlc into C), the simulator's transport, the robot
# node and the launcher, and their commands of the gibbsflock command line.
idlc_generate(TARGET gibbsflock_dds_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/gibbsflock_msgs.idl
  WARNINGS no-implicit-extensibility)
# The generated code is C: compiled in a C library of its own; C++ includes only its header.
get_target_property(gibbsflock_dds_idl_sources gibbsflock_dds_idl INTERFACE_SOURCES)
list(FILTER gibbsflock_dds_idl_sources INCLUDE REGEX "\\.c$")
add_library(gibbsflock_dds_msgs STATIC ${gibbsflock_dds_idl_sources})
set_target_properties(gibbsflock_dds_msgs PROPERTIES LINKER_LANGUAGE C)
add_dependencies(gibbsflock_dds_msgs gibbsflock_dds_idl_generate)
target_include_directories(gibbsflock_dds_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(gibbsflock_dds_msgs PUBLIC CycloneDDS::ddsc)

add_library(gibbsflock_dds STATIC src/common.cpp src/sim.cpp src/node.cpp src/launch.cpp)
target_include_directories(gibbsflock_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gibbsflock_dds PUBLIC gibbsflock PRIVATE gibbsflock_dds_msgs nlohmann_json::nlohmann_json)
target_compile_definitions(gibbsflock_dds PRIVATE
  GIBBSFLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GIBBSFLOCK_SHARE_DIR="${CMAKE_INSTALL_FULL_DATADIR}/gibbsflock")

# The command line's sim, launch and node (src/cli_*.cpp), linked into gibbsflock by framework/cli.
gibbsflock_cli_commands(TARGET gibbsflock_dds_cli SOURCES src/cli_args.cpp src/cli_sim.cpp src/cli_launch.cpp src/cli_node.cpp LINK gibbsflock_dds
  FUNCTION gibbsflock::dds::register_cli_commands)

install(FILES loopback.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/gibbsflock/dds)
