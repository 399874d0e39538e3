file(GLOB plugin_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${plugin_sources})
  get_filename_component(name ${src} NAME_WE)
  gibbsflock_add_plugin(${name} ${src})
endforeach()
# inter_robot's pairwise loop is written to be vectorised. Two flags let the
# compiler do it, and neither changes a computed value (IEEE operations, same
# order; this is not -ffast-math): -fno-math-errno (sqrt need not set errno)
# and -fno-trapping-math (it may evaluate both sides of a select, since no
# code here enables floating-point traps). The third, -ffp-contract=off, keeps
# the AVX2 and baseline builds of the loop from fusing multiply-adds, so both
# give the same bits.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/inter_robot.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
