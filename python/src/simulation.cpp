// gibbsflock.Simulation: a scene stepped from Python, lock-step, with the
// commands of `external` groups set from Python each step.
#include <pybind11/stl.h>

#include <chrono>
#include <optional>

#include "core.hpp"
#include "gibbsflock/errors.hpp"
#include "gibbsflock/metrics.hpp"
#include "gibbsflock/reference.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock::python {

namespace {

class PySimulation {
 public:
  PySimulation(ScenePtr scene, int threads) : scene_(std::move(scene)), threads_(threads) {
    if (threads < 1) throw ConfigError(SourceLoc{"threads", 0, 0}, "", "expected a whole number of at least 1");
    build();
  }

  // A fresh simulation of the same scene; with a seed, the scene loaded again with that seed.
  void reset(std::optional<uint64_t> seed) {
    if (seed) {
      SceneOptions o = scene_->options;
      o.seed = *seed;
      ScenePtr again;
      {
        py::gil_scoped_release nogil;
        again = load_scene_handle(scene_->file, o);
      }
      scene_ = std::move(again);
    }
    build();
  }

  void step(int64_t n) {
    if (n < 0) throw ConfigError(SourceLoc{"step", 0, 0}, "", "expected a number of steps of at least 0");
    if (sim_->step_index() + n > sim_->total_steps())
      throw RunError("step(" + std::to_string(n) + "): the scene lasts " + std::to_string(sim_->total_steps()) +
                     " steps (time.duration / time.dt) and " + std::to_string(sim_->step_index()) +
                     " are done; load it with a longer time.duration to step further");
    py::gil_scoped_release nogil;
    std::shared_lock lock(registry_mutex());
    for (int64_t k = 0; k < n; ++k) {
      sim_->step();
      if ((k + 1) % kSignalEvery == 0 && k + 1 < n) check_signals();  // Ctrl-C in a long step(n)
    }
  }

  py::tuple state() const {
    const auto& s = sim_->states();
    std::vector<Vec3> p(s.size()), v(s.size());
    for (size_t i = 0; i < s.size(); ++i) p[i] = s[i].p, v[i] = s[i].v;
    return py::make_tuple(rows3(p), rows3(v));
  }

  // The metrics of the finished run (metrics.json's text): after the last step.
  std::string metrics() {
    if (sim_->step_index() != sim_->total_steps())
      throw RunError("metrics(): the run has " + std::to_string(sim_->total_steps() - sim_->step_index()) +
                     " steps to go (metrics are those of a finished run)");
    if (!metrics_json_) {
      sim_->finish();
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
      RunMetrics m = sim_->metrics().result(*sim_, wall);
      m.plugins = scene_->scene.plugins;  // the provenance block, as run_scene writes it
      metrics_json_ = to_json(m);
    }
    return *metrics_json_;
  }

  void set_commands(const py::object& group, const py::array_t<double, py::array::c_style | py::array::forcecast>& u) {
    const int g = group_index(group);
    const GroupRuntime& gr = sim_->groups()[static_cast<size_t>(g)];
    if (!sim_->external(g))
      throw ConfigError(SourceLoc{"set_commands", 0, 0}, "",
                        "group " + gr.name + "'s commands come from its controller '" + gr.controller_type +
                            "'; only a group with `controller: {type: external}` takes them from set_commands");
    if (u.ndim() != 2 || u.shape(0) != gr.count || u.shape(1) != 3)
      throw ConfigError(SourceLoc{"set_commands", 0, 0}, "", "group " + gr.name + " takes a (" +
                                                                 std::to_string(gr.count) + ", 3) array of commands");
    std::vector<Vec3> rows(static_cast<size_t>(gr.count));
    auto r = u.unchecked<2>();
    for (py::ssize_t i = 0; i < gr.count; ++i) rows[static_cast<size_t>(i)] = Vec3(r(i, 0), r(i, 1), r(i, 2));
    sim_->set_commands(g, rows);
  }

  py::dict observation(int i);
  Simulation& sim() const { return *sim_; }
  const ScenePtr& scene() const { return scene_; }

 private:
  static constexpr int64_t kSignalEvery = 64;
  // The Python signal handlers, between two steps: their exception (KeyboardInterrupt) stops
  // step(n) with the steps done so far kept.
  static void check_signals() {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }

  void build() {
    SimulationOptions o;
    o.threads = threads_;
    o.external_groups = scene_->external_groups;
    metrics_json_.reset();
    py::gil_scoped_release nogil;
    std::shared_lock lock(registry_mutex());
    sim_.reset();
    sim_ = std::make_unique<Simulation>(scene_->scene, shared_registry(), o);
    sim_->start_commands();
    t0_ = std::chrono::steady_clock::now();
  }

  int group_index(const py::object& group) const {
    const auto& groups = sim_->groups();
    if (py::isinstance<py::int_>(group)) {
      const int g = group.cast<int>();
      if (g >= 0 && g < static_cast<int>(groups.size())) return g;
    } else {
      const std::string name = py::str(group);
      for (size_t g = 0; g < groups.size(); ++g)
        if (groups[g].name == name) return static_cast<int>(g);
    }
    std::string names;
    for (const auto& g : groups) names += (names.empty() ? "" : ", ") + g.name;
    throw ConfigError(SourceLoc{"set_commands", 0, 0}, "",
                      "no group " + std::string(py::str(group)) + " (the scene's: " + names + ")");
  }

  ScenePtr scene_;
  int threads_;
  std::unique_ptr<Simulation> sim_;
  std::optional<std::string> metrics_json_;
  std::chrono::steady_clock::time_point t0_;
};

py::dict beta_points(std::span<const BetaPoint> points) {
  std::vector<Vec3> p, v;
  std::vector<double> radius, age;
  std::vector<bool> dynamic;
  std::vector<int> source;
  for (const BetaPoint& b : points) {
    p.push_back(b.p), v.push_back(b.v), radius.push_back(b.radius), age.push_back(b.age);
    dynamic.push_back(b.dynamic), source.push_back(b.source);
  }
  py::dict d;
  d["p"] = rows3(p);
  d["v"] = rows3(v);
  d["radius"] = py::array(py::cast(radius));
  d["dynamic"] = py::array(py::cast(dynamic));
  d["source"] = py::array(py::cast(source));
  d["age"] = py::array(py::cast(age));
  return d;
}

// What robot i's controller sees this step: its clique (itself first, then the neighbours it
// heard), the beta-points it perceives, its group's reference now, the limits.
py::dict PySimulation::observation(int i) {
  if (i < 0 || i >= sim_->robot_count())
    throw ConfigError(SourceLoc{"observation", 0, 0}, "", "no robot " + std::to_string(i) + " (the scene has " +
                                                              std::to_string(sim_->robot_count()) + ")");
  sim_->prepare_step();
  const Observation obs = sim_->observation(i);
  std::vector<Vec3> p, v, u_prev;
  std::vector<int> ids;
  std::vector<double> ages;
  for (const Agent& a : obs.clique) {
    p.push_back(a.state.p), v.push_back(a.state.v), u_prev.push_back(a.u_prev);
    ids.push_back(a.id), ages.push_back(a.age);
  }
  const ReferenceSample ref = obs.reference->sample(obs.t);
  py::dict clique;
  clique["id"] = py::array(py::cast(ids));
  clique["p"] = rows3(p);
  clique["v"] = rows3(v);
  clique["u_prev"] = rows3(u_prev);
  clique["age"] = py::array(py::cast(ages));
  py::dict d;
  d["t"] = obs.t, d["dt"] = obs.dt, d["step"] = obs.step;
  d["clique"] = clique;
  d["obstacles"] = beta_points(sim_->perceived(i));
  d["reference"] = py::dict(py::arg("p") = vec3(ref.p), py::arg("v") = vec3(ref.v));
  const Limits& l = obs.limits;
  d["limits"] = py::dict(py::arg("radius") = l.radius, py::arg("v_max") = l.v_max, py::arg("u_max") = l.u_max,
                         py::arg("sensing_radius") = l.sensing_radius);
  return d;
}

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<PySimulation>(m, "Simulation", "a scene stepped from Python (lock-step)")
      .def(py::init<ScenePtr, int>(), py::arg("scene"), py::arg("threads") = 1)
      .def("reset", &PySimulation::reset, py::arg("seed") = py::none(),
           "start again from t = 0; with a seed, the scene loaded again with it")
      .def("step", &PySimulation::step, py::arg("n") = 1, "n steps (the GIL released)")
      .def("state", &PySimulation::state, "positions and velocities, two (robots, 3) arrays (copies)")
      .def("_metrics", &PySimulation::metrics)
      .def("set_commands", &PySimulation::set_commands, py::arg("group"), py::arg("u"),
           "the commands of an external group (name or index) for the coming step, a (robots, 3) array")
      .def("observation", &PySimulation::observation, py::arg("robot"),
           "what robot i's controller sees this step (clique, obstacles, reference, limits)")
      .def_property_readonly("t", [](const PySimulation& s) { return s.sim().time(); })
      .def_property_readonly("step_index", [](const PySimulation& s) { return s.sim().step_index(); })
      .def_property_readonly("total_steps", [](const PySimulation& s) { return s.sim().total_steps(); })
      .def_property_readonly("dt", [](const PySimulation& s) { return s.sim().dt(); })
      .def_property_readonly("robots", [](const PySimulation& s) { return s.sim().robot_count(); })
      .def_property_readonly("scene", [](const PySimulation& s) { return s.scene(); })
      .def_property_readonly("robot_group", [](const PySimulation& s) {
        std::vector<std::string> out;
        for (int i = 0; i < s.sim().robot_count(); ++i) out.push_back(s.sim().scene().group_of_robot(i).name);
        return out;
      });
}

}  // namespace gibbsflock::python
