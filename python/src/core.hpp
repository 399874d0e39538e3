// What the binding files of the module share: the process's plugin registry, a
// loaded scene as Python sees it, and the numpy conversions.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <shared_mutex>
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/registry.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/scene.hpp"

namespace gibbsflock::python {

namespace py = pybind11;

// The registry every scene of this interpreter is loaded and run with: the plugin folders the
// command line searches (GIBBSFLOCK_PLUGIN_PATH, the build tree's, the install prefix's), then
// the module's own plugins folder (the `external` controller). Built at the first use.
Registry& shared_registry();

// A loaded scene and how it was loaded, so that compare() and Simulation.reset() can load it
// again with another controller or seed.
struct SceneHandle {
  std::string file;
  SceneOptions options;
  LoadedScene scene;
  // Groups whose controller type is `external`: their commands come from Simulation.set_commands.
  std::vector<std::string> external_groups;
};
using ScenePtr = std::shared_ptr<SceneHandle>;

// Loading a scene may load `library:` plugins into the registry: it takes this exclusively,
// a run or a simulation shares it.
std::shared_mutex& registry_mutex();

// Loads `file` with these options into the shared registry. Throws ConfigError.
ScenePtr load_scene_handle(const std::string& file, const SceneOptions& options);

// A copy of n rows of three doubles, as a (n, 3) float64 array.
py::array_t<double> rows3(std::span<const Vec3> rows);
// A copy of one vector, as a (3,) float64 array.
py::array_t<double> vec3(const Vec3& v);
// A read-only (rows, cols, 3) view of doubles starting at `first`, with the row and column
// strides in bytes; `owner` keeps the memory alive.
py::array_t<double> view3(const double* first, size_t rows, size_t cols, size_t row_stride, size_t col_stride,
                          py::handle owner);

// The trajectory of a run as numpy arrays (views into `result`, kept alive by them): t, p, v,
// u_cmd, u, group, id.
py::dict trajectory_dict(std::shared_ptr<RunResult> result, const LoadedScene& scene);

// The binding of each part, called by the module's definition.
void bind_scene(py::module_& m);
void bind_run(py::module_& m);
void bind_simulation(py::module_& m);

}  // namespace gibbsflock::python
