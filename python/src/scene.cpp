// gibbsflock.load_scene and the Scene object: a scene loaded as `gibbsflock run`
// loads it (--controller, --set PATH=VALUE in order, --seed).
#include <pybind11/stl.h>

#include <shared_mutex>

#include "core.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/params.hpp"

namespace gibbsflock::python {

std::shared_mutex& registry_mutex() {
  static std::shared_mutex m;
  return m;
}

namespace {

std::vector<std::string> groups_with_controller(const LoadedScene& scene, const std::string& type) {
  std::vector<std::string> out;
  for (const Params& g : scene.params.get_records("groups"))
    if (g.get_plugin("controller").type == type) out.push_back(g.get_string("name"));
  return out;
}

// Overrides as the command line's --set takes them: "PATH=VALUE" texts, or (path, value)
// pairs whose value is YAML text already.
SceneOptions scene_options(const std::string& controller, const std::vector<std::pair<std::string, std::string>>& sets,
                           std::optional<uint64_t> seed) {
  SceneOptions o;
  o.controller = controller;
  for (const auto& [path, value] : sets) o.overrides.push_back(Override{path, value});
  o.seed = seed;
  return o;
}

py::list group_list(const LoadedScene& scene) {
  py::list out;
  for (const Params& g : scene.params.get_records("groups")) {
    py::dict d;
    d["name"] = g.get_string("name");
    d["count"] = g.get_int("count");
    d["controller"] = g.get_plugin("controller").type;
    out.append(d);
  }
  return out;
}

int robot_count(const LoadedScene& scene) {
  int64_t n = 0;
  for (const Params& g : scene.params.get_records("groups")) n += g.get_int("count");
  return static_cast<int>(n);
}

}  // namespace

ScenePtr load_scene_handle(const std::string& file, const SceneOptions& options) {
  Registry& registry = shared_registry();
  // `library:` keys load plugins into the registry, which running scenes read.
  std::unique_lock lock(registry_mutex());
  auto h = std::make_shared<SceneHandle>();
  h->file = file;
  h->options = options;
  h->scene = load_scene(file, options, registry);
  h->external_groups = groups_with_controller(h->scene, "external");
  return h;
}

void bind_scene(py::module_& m) {
  py::class_<SceneHandle, std::shared_ptr<SceneHandle>>(m, "Scene",
                                                        "a validated scene (gibbsflock.load_scene): presets and "
                                                        "overrides applied, defaults filled in")
      .def_property_readonly("file", [](const SceneHandle& s) { return s.file; })
      .def_property_readonly("name", [](const SceneHandle& s) { return s.scene.params.get_string("name"); })
      .def_property_readonly("seed", [](const SceneHandle& s) { return s.scene.params.get_int("seed"); })
      .def_property_readonly("controller", [](const SceneHandle& s) { return s.options.controller; })
      .def_property_readonly("robots", [](const SceneHandle& s) { return robot_count(s.scene); })
      .def_property_readonly("groups", [](const SceneHandle& s) { return group_list(s.scene); },
                             "name, count and controller type of every group, in the scene's order")
      .def_property_readonly("external_groups", [](const SceneHandle& s) { return s.external_groups; })
      .def_property_readonly("presets", [](const SceneHandle& s) { return s.scene.presets_used; })
      .def_property_readonly("config", [](const SceneHandle& s) { return effective_config_yaml(s.scene); },
                             "the effective configuration as YAML (config.yaml of a result folder)")
      .def("__repr__", [](const SceneHandle& s) {
        return "<gibbsflock.Scene " + s.scene.params.get_string("name") + " seed " +
               std::to_string(s.scene.params.get_int("seed")) + ", " + std::to_string(robot_count(s.scene)) +
               " robots>";
      });
  m.def(
      "_load_scene",
      [](const std::string& file, const std::string& controller,
         const std::vector<std::pair<std::string, std::string>>& sets, std::optional<uint64_t> seed) {
        const SceneOptions options = scene_options(controller, sets, seed);
        py::gil_scoped_release nogil;  // a run in another thread may need the GIL to finish
        return load_scene_handle(file, options);
      },
      py::arg("file"), py::arg("controller"), py::arg("overrides"), py::arg("seed"));
  m.def("_parse_override", [](const std::string& text) {
    const Override o = parse_override(text);
    return std::make_pair(o.path, o.value);
  });
}

}  // namespace gibbsflock::python
