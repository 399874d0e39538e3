# The OMPL reference planner, built as the plugin `ompl` into the normal plugin folder.
#
# OMPL 1.5 (Debian bookworm) exports no target, only variables (omplConfig.cmake; ompl::ompl comes in 1.7):
# OMPL_INCLUDE_DIRS (/usr/include/ompl-1.5 plus /usr/include and Eigen) and OMPL_LIBRARIES
# (libompl.so, three boost libraries and a bare `ode`). They are wrapped here in one INTERFACE
# target. /usr/include is left out of the include path: as -isystem it breaks libstdc++'s
# #include_next; Eigen already comes with gibbsflock.
find_package(ompl 1.5 REQUIRED)

set(gibbsflock_ompl_include_dirs ${OMPL_INCLUDE_DIRS})
list(FILTER gibbsflock_ompl_include_dirs EXCLUDE REGEX "^/usr/include/?$")
set(gibbsflock_ompl_libraries "")
foreach(lib ${OMPL_LIBRARIES})
  if(lib STREQUAL "ode")
    # A bare name in OMPL's config: resolve it, so a missing libode-dev fails here, clearly.
    find_library(GIBBSFLOCK_ODE_LIBRARY NAMES ode)
    if(NOT GIBBSFLOCK_ODE_LIBRARY)
      message(FATAL_ERROR "OMPL lists the library 'ode', which was not found: install libode-dev")
    endif()
    list(APPEND gibbsflock_ompl_libraries ${GIBBSFLOCK_ODE_LIBRARY})
  else()
    list(APPEND gibbsflock_ompl_libraries ${lib})
  endif()
endforeach()

add_library(gibbsflock_ompl_libs INTERFACE)
target_include_directories(gibbsflock_ompl_libs SYSTEM INTERFACE ${gibbsflock_ompl_include_dirs})
target_link_libraries(gibbsflock_ompl_libs INTERFACE ${gibbsflock_ompl_libraries})
add_library(gibbsflock::ompl_libs ALIAS gibbsflock_ompl_libs)

# fcl: its free-space check collides with the shapes' primitives (gibbsflock/fcl_shapes.hpp).
gibbsflock_add_plugin(ompl ompl_reference.cpp ompl_free_space.cpp ompl_legs.cpp LIBS gibbsflock::ompl_libs fcl)
