// The extension module gibbsflock._core: the errors, the shared registry and
// plugins(); the scene, run and simulation bindings are in their own files.
#include <dlfcn.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <filesystem>
#include <mutex>

#include "core.hpp"
#include "gibbsflock/batch.hpp"
#include "gibbsflock/errors.hpp"
#include "gibbsflock/params.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::python {

namespace {

// The folder of this extension module (dladdr on one of its own symbols), "" if unknown.
fs::path module_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&module_dir), &info) == 0 || info.dli_fname == nullptr) return {};
  return fs::path(info.dli_fname).parent_path();
}

// The command line's search path (registry.hpp) with the module in place of the executable: a
// relocated install's plugin folder, found from the package, before the build tree's; then the
// package's own `plugins` folder (the plugins that only make sense from Python).
std::vector<std::string> plugin_search_path() {
  std::vector<std::string> dirs = Registry::default_search_path({});
  const fs::path here = module_dir();
  if (here.empty()) return dirs;
  std::error_code ec;
  // The executable is python3, never of the build tree: the module of a build tree searches that
  // build tree's plugins itself (before the install prefix, the last entry), as its programs do.
  const fs::path root = fs::path(GIBBSFLOCK_BUILD_ROOT).lexically_normal();
  const std::string build_plugins = fs::path(GIBBSFLOCK_BUILD_PLUGIN_DIR).lexically_normal().string();
  const fs::path rel = here.lexically_normal().lexically_relative(root);
  const bool in_build_tree = !rel.empty() && *rel.begin() != "..";
  if (in_build_tree && std::find(dirs.begin(), dirs.end(), build_plugins) == dirs.end())
    dirs.insert(dirs.empty() ? dirs.end() : dirs.end() - 1, build_plugins);
  const fs::path relocated = (here / GIBBSFLOCK_PACKAGE_TO_PLUGINS).lexically_normal();
  if (fs::is_directory(relocated, ec) && std::find(dirs.begin(), dirs.end(), relocated.string()) == dirs.end()) {
    auto build = std::find(dirs.begin(), dirs.end(), fs::path(GIBBSFLOCK_BUILD_PLUGIN_DIR).lexically_normal().string());
    dirs.insert(build, relocated.string());
  }
  if (fs::is_directory(here / "plugins", ec)) dirs.push_back((here / "plugins").string());
  return dirs;
}

py::list parameter_list(const std::vector<ParamSpec>& specs) {
  py::list out;
  for (const ParamSpec& s : specs) {
    py::dict d;
    d["name"] = s.name;
    d["type"] = to_string(s.type);
    d["default"] = s.default_str();
    d["unit"] = s.unit;
    d["doc"] = s.doc;
    if (!s.fields.empty()) d["fields"] = parameter_list(s.fields);
    out.append(d);
  }
  return out;
}

// Every plugin found, as `gibbsflock plugins` lists them. Copied under the registry's lock with
// the GIL released (a simulation being built may hold the lock and wait for the GIL).
py::list plugin_list() {
  std::vector<PluginInfo> infos;
  {
    py::gil_scoped_release nogil;
    Registry& registry = shared_registry();
    std::shared_lock lock(registry_mutex());
    for (const PluginInfo* p : registry.all()) infos.push_back(*p);
  }
  py::list out;
  for (const PluginInfo* p = infos.data(); p != infos.data() + infos.size(); ++p) {
    py::dict d;
    d["kind"] = p->kind;
    d["type"] = p->type;
    d["summary"] = p->summary;
    d["library"] = p->library_path;
    d["parameters"] = parameter_list(p->parameters);
    out.append(d);
  }
  return out;
}

// C++ errors become the module's exceptions with the message the command line prints
// after "error: ".
void register_errors(py::module_& m) {
  static py::exception<std::runtime_error> base(m, "Error");
  static py::exception<ConfigError> config(m, "ConfigError", base.ptr());
  static py::exception<PluginLoadError> plugin(m, "PluginError", base.ptr());
  static py::exception<RunError> run(m, "RunError", base.ptr());
  static py::exception<OutputError> output(m, "OutputError", base.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      config(e.what());
    } catch (const PluginLoadError& e) {
      plugin(e.what());
    } catch (const RunError& e) {
      run(e.what());
    } catch (const RunErrorInBatch& e) {
      run(e.what());
    } catch (const OutputError& e) {
      output(e.what());
    } catch (const RunInterrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    }
  });
}

}  // namespace

Registry& shared_registry() {
  static std::once_flag once;
  static Registry registry;
  std::call_once(once, [] { registry.load_directories(plugin_search_path()); });
  return registry;
}

}  // namespace gibbsflock::python

PYBIND11_MODULE(_core, m) {
  using namespace gibbsflock::python;
  m.doc() = "gibbsflock's compiled core: scenes, runs and stepping (see the package gibbsflock)";
  register_errors(m);
  m.def("plugins", &plugin_list, "every plugin found: kind, type, summary, library and parameters");
  m.def(
      "plugin_directories",
      [] {
        py::gil_scoped_release nogil;
        return shared_registry().searched_directories();
      },
      "the folders searched for plugins, in order");
  bind_scene(m);
  bind_run(m);
  bind_simulation(m);
}
