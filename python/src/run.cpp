// gibbsflock.run and gibbsflock.compare: runs in memory (run_scene with the
// trajectory sink, and a result folder when asked), the GIL released.
#include <pybind11/stl.h>

#include <filesystem>

#include "core.hpp"
#include "gibbsflock/batch.hpp"
#include "gibbsflock/errors.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::python {

namespace {

// Ctrl-C while a run has released the GIL: every few steps the Python signal handlers run.
// KeyboardInterrupt ends the run as SIGINT ends the command line's (the folder marked
// interrupted after this step; KeyboardInterrupt again in Python); any other exception a
// handler raises ends it as a fault and reaches Python as it is.
class PythonSignals : public StepObserver {
 public:
  void on_step(const Simulation& sim, const StepView& step) override {
    (void)sim;
    if (step.step % kEvery != 0) return;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() == 0) return;
    if (!PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) throw py::error_already_set();
    PyErr_Clear();
    throw RunInterruptedAt(step.step + 1);
  }

 private:
  static constexpr int64_t kEvery = 64;
};

void check_threads(int threads) {
  if (threads < 1) throw ConfigError(SourceLoc{"threads", 0, 0}, "", "expected a whole number of at least 1");
}

// A scene with an external group has no commands for its robots without a Simulation.
void refuse_external(const SceneHandle& s, const std::string& what) {
  if (s.external_groups.empty()) return;
  throw ConfigError(SourceLoc{s.file, 0, 0}, "groups." + s.external_groups.front() + ".controller",
                    "an `external` controller takes its commands from Simulation.set_commands; " + what +
                        " has no one to set them (step a gibbsflock.Simulation instead)");
}

py::tuple run_binding(const ScenePtr& s, int threads, const std::string& out, bool force) {
  check_threads(threads);
  refuse_external(*s, "gibbsflock.run");
  auto result = std::make_shared<RunResult>();
  PythonSignals signals;
  RunOptions options;
  options.threads = threads;
  options.keep_trajectory = true;
  options.out_dir = out;
  options.force = force;
  options.observers.push_back(&signals);
  {
    py::gil_scoped_release nogil;
    std::shared_lock lock(registry_mutex());
    *result = run_scene(s->scene, shared_registry(), options);
  }
  return py::make_tuple(result->metrics_json, result->success, trajectory_dict(result, s->scene), result->out_dir);
}

std::vector<BatchJob> comparison_jobs(const SceneHandle& s, const std::vector<std::string>& controllers,
                                      const std::vector<uint64_t>& seeds, const std::string& out) {
  std::vector<BatchJob> jobs;
  for (const std::string& c : controllers)
    for (uint64_t seed : seeds) {
      SceneOptions o = s.options;
      o.controller = c;
      o.seed = seed;
      const ScenePtr h = load_scene_handle(s.file, o);
      refuse_external(*h, "gibbsflock.compare");
      const std::string dir = out.empty() ? "" : (fs::path(out) / (c + "-seed" + std::to_string(seed))).string();
      jobs.push_back(BatchJob{h->scene, dir});
    }
  return jobs;
}

// Every run's metrics.json text, success, summary metrics and folder, [controller][seed]; with a
// folder, the runs' folders and comparison.json/.md as `gibbsflock compare --out` writes them.
py::list compare_binding(const ScenePtr& s, const std::vector<std::string>& controllers,
                         const std::vector<uint64_t>& seeds, int threads, const std::string& out, bool force) {
  check_threads(threads);
  if (controllers.empty() || seeds.empty())
    throw ConfigError(SourceLoc{"compare", 0, 0}, "", "at least one controller and one seed are needed");
  std::vector<RunResult> results;
  ComparisonInput in;
  {
    py::gil_scoped_release nogil;
    const std::vector<BatchJob> jobs = comparison_jobs(*s, controllers, seeds, out);
    if (!out.empty()) prepare_output_dir(out, force);
    std::shared_lock lock(registry_mutex());
    results = run_batch(jobs, shared_registry(), threads, force, {});
    in.scene_name = s->scene.params.get_string("name");
    in.seeds = seeds;
    in.controllers = controllers;
    in.results = std::vector<std::vector<RunResult>>(controllers.size());
    in.dirs = std::vector<std::vector<std::string>>(controllers.size());
    for (size_t k = 0; k < results.size(); ++k) {
      const size_t c = k / seeds.size();
      in.results[c].push_back(results[k]);
      in.dirs[c].push_back(controllers[c] + "-seed" + std::to_string(seeds[k % seeds.size()]));
    }
    if (!out.empty()) write_comparison(out, in);
  }
  py::list rows;
  for (size_t c = 0; c < controllers.size(); ++c) {
    py::list row;
    for (const RunResult& r : in.results[c])
      row.append(py::make_tuple(r.metrics_json, r.success, summary_of(r.metrics), r.out_dir));
    rows.append(row);
  }
  return rows;
}

}  // namespace

py::array_t<double> rows3(std::span<const Vec3> rows) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), py::ssize_t{3}});
  auto w = a.mutable_unchecked<2>();
  for (size_t i = 0; i < rows.size(); ++i)
    for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = rows[i][k];
  return a;
}

py::array_t<double> vec3(const Vec3& v) {
  py::array_t<double> a(py::ssize_t{3});
  for (int k = 0; k < 3; ++k) a.mutable_at(k) = v[k];
  return a;
}

py::array_t<double> view3(const double* first, size_t rows, size_t cols, size_t row_stride, size_t col_stride,
                          py::handle owner) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols), py::ssize_t{3}},
                        {static_cast<py::ssize_t>(row_stride), static_cast<py::ssize_t>(col_stride),
                         static_cast<py::ssize_t>(sizeof(double))},
                        first, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::dict trajectory_dict(std::shared_ptr<RunResult> result, const LoadedScene& scene) {
  const Trajectory& tr = result->trajectory;
  // The arrays are views into the run's trajectory; this capsule keeps it alive as long as one does.
  py::capsule owner(new std::shared_ptr<RunResult>(result),
                    [](void* p) { delete static_cast<std::shared_ptr<RunResult>*>(p); });
  const size_t steps = tr.t.size(), robots = static_cast<size_t>(tr.robots);
  const size_t state_row = robots * sizeof(RobotState), vec_row = robots * sizeof(Vec3);
  static const RobotState probe;
  const size_t v_offset = static_cast<size_t>(reinterpret_cast<const char*>(probe.v.data()) -
                                              reinterpret_cast<const char*>(probe.p.data()));
  const double* states = tr.states.empty() ? nullptr : tr.states.front().p.data();
  py::dict d;
  const py::ssize_t rows = static_cast<py::ssize_t>(steps), stride = static_cast<py::ssize_t>(sizeof(double));
  py::array_t<double> t({rows}, {stride}, tr.t.data(), owner);
  t.attr("setflags")(py::arg("write") = false);
  d["t"] = t;
  const double* velocities = states ? states + v_offset / sizeof(double) : nullptr;
  const double* u_cmd = tr.u_cmd.empty() ? nullptr : tr.u_cmd.front().data();
  const double* u_applied = tr.u_applied.empty() ? nullptr : tr.u_applied.front().data();
  d["p"] = view3(states, steps, robots, state_row, sizeof(RobotState), owner);
  d["v"] = view3(velocities, steps, robots, state_row, sizeof(RobotState), owner);
  d["u_cmd"] = view3(u_cmd, steps, robots, vec_row, sizeof(Vec3), owner);
  d["u"] = view3(u_applied, steps, robots, vec_row, sizeof(Vec3), owner);
  py::list groups;
  for (const Params& g : scene.params.get_records("groups"))
    for (int64_t k = 0; k < g.get_int("count"); ++k) groups.append(g.get_string("name"));
  d["group"] = py::module_::import("numpy").attr("array")(groups);
  py::array_t<int64_t> ids(static_cast<py::ssize_t>(robots));
  for (size_t i = 0; i < robots; ++i) ids.mutable_at(static_cast<py::ssize_t>(i)) = static_cast<int64_t>(i);
  d["id"] = ids;
  return d;
}

void bind_run(py::module_& m) {
  m.def("_run", &run_binding, py::arg("scene"), py::arg("threads"), py::arg("out"), py::arg("force"));
  m.def("_compare", &compare_binding, py::arg("scene"), py::arg("controllers"), py::arg("seeds"), py::arg("threads"),
        py::arg("out"), py::arg("force"));
  m.def("_summary_metrics", [] { return summary_metrics(); });
}

}  // namespace gibbsflock::python
