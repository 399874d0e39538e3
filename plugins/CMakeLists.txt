# Every .cpp in these folders is one plugin, built as lib gibbsflock_<file>.so.
# Plugins that need extra libraries list them in a folder's CMakeLists.
add_subdirectory(sdk)
foreach(kind energies samplers obstacles controllers references sensing)
  add_subdirectory(${kind})
endforeach()
