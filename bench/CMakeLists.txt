# Google Benchmark programs. Figures go to docs/performance.md with the command
# that made them; no test asserts a time.
find_package(benchmark REQUIRED)
add_executable(bench_control bench_control.cpp)
target_link_libraries(bench_control PRIVATE gibbsflock benchmark::benchmark)
target_compile_definitions(bench_control PRIVATE GIBBSFLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
get_property(all_plugins GLOBAL PROPERTY GIBBSFLOCK_PLUGIN_TARGETS)
add_dependencies(bench_control ${all_plugins})

# Instruction counts of one robot's control step under callgrind (docs/performance.md).
if(EXISTS /usr/include/valgrind/callgrind.h)
  add_executable(callgrind_step callgrind_step.cpp)
  target_link_libraries(callgrind_step PRIVATE gibbsflock)
  target_compile_definitions(callgrind_step PRIVATE GIBBSFLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(callgrind_step ${all_plugins})
endif()
