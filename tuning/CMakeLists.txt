# Offline gain tuning: search spaces over declared plugin parameters, objectives
# over the run metrics, NLopt and Ceres backends, and the `gibbsflock tune` command.
# Added by the top-level CMakeLists.txt when GIBBSFLOCK_TUNING is on (it finds NLopt and Ceres).

add_library(gibbsflock_tuning STATIC
  src/space.cpp
  src/objective.cpp
  src/optimizer.cpp
  src/nlopt_backend.cpp
  src/ceres_backend.cpp
  src/evaluator.cpp
  src/tune.cpp
  src/tuned_preset.cpp
  src/tuned_compare.cpp
  src/report.cpp
)
target_include_directories(gibbsflock_tuning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Ceres::ceres is the static libceres.a; that is fine here because it only ends up
# in executables (gibbsflock, the tests), never in a shared library.
# nlohmann_json is public: objective.hpp returns the objective as a json.
target_link_libraries(gibbsflock_tuning PUBLIC gibbsflock nlohmann_json::nlohmann_json PRIVATE NLopt::nlopt
  Ceres::ceres Threads::Threads)
target_compile_definitions(gibbsflock_tuning PRIVATE
  GIBBSFLOCK_TUNING_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  GIBBSFLOCK_TUNING_SHARE_DIR="${CMAKE_INSTALL_FULL_DATADIR}/gibbsflock/tuning")

# The command line's `tune` and `compare --tuned` (src/tune_command.cpp), linked into
# gibbsflock by framework/cli.
gibbsflock_cli_commands(TARGET gibbsflock_tuning_cli SOURCES src/tune_command.cpp LINK gibbsflock_tuning
  FUNCTION gibbsflock::tuning::register_cli_commands)

install(DIRECTORY spaces objectives DESTINATION ${CMAKE_INSTALL_DATADIR}/gibbsflock/tuning)
install(PROGRAMS plot_convergence.py DESTINATION ${CMAKE_INSTALL_DATADIR}/gibbsflock/tuning)
