#include "gibbsflock/run.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/recorder.hpp"
#include "gibbsflock/simulator.hpp"

namespace fs = std::filesystem;

namespace gibbsflock {

namespace {
// The files a run writes; --force removes exactly these, nothing else.
const char* kResultFiles[] = {"config.yaml",   "scene.json",      "trajectory.csv", "trajectory.csv.partial",
                              "metrics.json",  "status.json",     "FAILED"};
}  // namespace

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError("cannot write " + path);
    out << text;
    out.flush();
    if (!out) throw OutputError("error writing " + path);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw OutputError("cannot write " + path + ": " + ec.message());
}

void prepare_output_dir(const std::string& dir, bool force) {
  std::error_code ec;
  if (dir.empty()) throw OutputError("no output folder given");
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw OutputError("output path " + dir + " exists and is not a folder");
    if (!fs::is_empty(dir, ec)) {
      if (!force) throw OutputError("result folder " + dir + " already exists; pass --force to replace it");
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        bool ours = name.rfind("reference_", 0) == 0 || name.rfind("fig_", 0) == 0;
        for (const char* f : kResultFiles) ours = ours || name == f;
        if (ours) fs::remove_all(e.path(), ec);
      }
    }
  } else {
    fs::create_directories(dir, ec);
    if (ec) throw OutputError("cannot create output folder " + dir + ": " + ec.message());
  }
  if (access(dir.c_str(), W_OK) != 0) throw OutputError("output folder " + dir + " is not writable");
}

void check_output_dir(const std::string& dir, bool force) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw OutputError("output path " + dir + " exists and is not a folder");
  if (!force && !fs::is_empty(dir, ec))
    throw OutputError("result folder " + dir + " already exists; pass --force to replace it");
}

RunResult run_scene(const LoadedScene& scene, const Registry& registry, const RunOptions& options) {
  using nlohmann::json;
  // An existing result folder is refused before anything is built; the
  // simulation (plugins, planners, start checks) is built before the folder is
  // touched, so a configuration error leaves no folder behind.
  check_output_dir(options.out_dir, options.force);
  std::unique_ptr<Simulation> sim =
      std::make_unique<Simulation>(scene, registry, SimulationOptions{options.threads, options.transport});
  prepare_output_dir(options.out_dir, options.force);
  const fs::path out(options.out_dir);
  write_file_atomic((out / "status.json").string(), json{{"status", "running"}}.dump() + "\n");

  auto fail = [&](const std::string& what) {
    try {
      write_file_atomic((out / "status.json").string(), json{{"status", "failed"}, {"error", what}}.dump(2) + "\n");
      write_file_atomic((out / "FAILED").string(), what + "\n");
    } catch (...) {
    }
  };

  const int64_t record_every = scene.params.get_section("output").get_int("record_every");
  const std::string partial = (out / "trajectory.csv.partial").string();
  std::unique_ptr<TrajectoryWriter> writer_owner;
  try {
    write_file_atomic((out / "config.yaml").string(), effective_config_yaml(scene));
    write_file_atomic((out / "scene.json").string(), sim->scene_geometry_json());
    for (const auto& g : sim->groups()) {
      std::string csv = "t,px,py,pz,vx,vy,vz\n";
      const double t_end = static_cast<double>(sim->total_steps()) * sim->dt();
      for (const auto& [t, s] : g.reference->tabulate(sim->dt(), t_end)) {
        csv += format_double(t);
        for (const Vec3* v : {&s.p, &s.v})
          for (int a = 0; a < 3; ++a) csv += "," + format_double((*v)[a]);
        csv += "\n";
      }
      write_file_atomic((out / ("reference_" + g.name + ".csv")).string(), csv);
    }
    writer_owner = std::make_unique<TrajectoryWriter>(partial);
  } catch (const std::exception& e) {
    fail(e.what());
    throw;
  }
  TrajectoryWriter& writer = *writer_owner;
  std::vector<RobotState> before;
  auto t0 = std::chrono::steady_clock::now();
  try {
    if (options.transport) {
      options.transport->start(*sim);
      t0 = std::chrono::steady_clock::now();  // the wall time of the run, not of waiting for the nodes
    }
    while (sim->step_index() < sim->total_steps()) {
      const int64_t k = sim->step_index();
      const double t = sim->time();
      before = sim->states();
      sim->step();
      if (k % record_every == 0) {
        for (int i = 0; i < sim->robot_count(); ++i) {
          const auto& g = sim->groups()[static_cast<size_t>(sim->robot_group()[static_cast<size_t>(i)])];
          writer.row(t, g.name, i, before[static_cast<size_t>(i)], sim->u_cmd()[static_cast<size_t>(i)],
                     sim->u_applied()[static_cast<size_t>(i)]);
        }
      }
      if (options.progress) options.progress(sim->step_index(), sim->total_steps());
    }
    sim->finish();
    if (options.transport) options.transport->stop(*sim);
    for (int i = 0; i < sim->robot_count(); ++i) {
      const auto& g = sim->groups()[static_cast<size_t>(sim->robot_group()[static_cast<size_t>(i)])];
      writer.row(sim->time(), g.name, i, sim->states()[static_cast<size_t>(i)], Vec3::Zero(), Vec3::Zero());
    }
    writer.close();
  } catch (const std::exception& e) {
    try {
      if (options.transport) options.transport->stop(*sim);
    } catch (...) {
    }
    try {
      writer.close();
    } catch (...) {
    }
    fail(e.what());
    throw;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::error_code ec;
  fs::rename(partial, out / "trajectory.csv", ec);
  if (ec) throw OutputError("cannot finish trajectory.csv: " + ec.message());
  RunResult r;
  r.metrics = sim->metrics().result(*sim, wall);
  r.metrics_json = to_json(r.metrics);
  r.success = r.metrics.success;
  r.out_dir = options.out_dir;
  write_file_atomic((out / "metrics.json").string(), r.metrics_json);
  write_file_atomic((out / "status.json").string(), json{{"status", "complete"}, {"success", r.success}}.dump(2) + "\n");
  return r;
}

}  // namespace gibbsflock
