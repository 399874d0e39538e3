# libFuzzer targets (clang only; configure with -DGIBBSFLOCK_FUZZ=ON, which
# also instruments the host with -fsanitize=fuzzer-no-link). See scripts/fuzz.
foreach(name fuzz_scene_loader fuzz_set_parser)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE gibbsflock)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE
    GIBBSFLOCK_FUZZ_PLUGIN_DIR="${GIBBSFLOCK_PLUGIN_BUILD_DIR}"
    GIBBSFLOCK_FUZZ_SCENE_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  get_property(all_plugins GLOBAL PROPERTY GIBBSFLOCK_PLUGIN_TARGETS)
  add_dependencies(${name} ${all_plugins})
endforeach()
