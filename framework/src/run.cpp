// One run: the simulation, its sinks (a result folder, the trajectory in
// memory) and its honest end (complete, failed, interrupted).
#include "gibbsflock/run.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "gibbsflock/interrupt.hpp"
#include "gibbsflock/simulator.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace gibbsflock {

namespace {
// The files a run writes; --force removes exactly these, nothing else.
const char* kResultFiles[] = {"config.yaml",   "scene.json",  "trajectory.csv", "trajectory.csv.partial",
                              "distances.csv", "distances.csv.partial", "metrics.json", "status.json", "FAILED",
                              ".space_for_status"};
// Room kept free while a run records, so that its end (status.json, FAILED) can be written on a
// full disk: released just before.
constexpr size_t kStatusReserve = 64 * 1024;

// At least this many bytes per recorded robot row: trajectory.csv (t, group, id and 12 numbers,
// most of them 17 significant digits in flight) and distances.csv. A lower bound, so a run that
// would fit is never refused.
constexpr uint64_t kMinBytesPerRobotRow = 100 + 30;

std::string gigabytes(uint64_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g GB", static_cast<double>(bytes) / 1e9);
  return buf;
}

// The folder sink: what a run writes into its result folder, and how it ends there.
class ResultFolder {
 public:
  ResultFolder(const std::string& dir, bool force, const LoadedScene& scene, const Simulation& sim) : dir_(dir) {
    prepare_output_dir(dir, force);
    status(json{{"status", "running"}});
    write_file_atomic(path(".space_for_status"), std::string(kStatusReserve, 'x'));  // not zeros: no compression
    try {
      write_file_atomic(path("config.yaml"), effective_config_yaml(scene));
      write_file_atomic(path("scene.json"), scene_geometry_json(sim.scene()));
      const double t_end = static_cast<double>(sim.total_steps()) * sim.dt();
      for (const auto& g : sim.groups())
        write_file_atomic(path("reference_" + g.name + ".csv"), reference_csv(*g.reference, sim.dt(), t_end));
      const int64_t every = sim.scene().settings().record_every;
      trajectory_.emplace(path("trajectory.csv.partial"), every);
      distances_.emplace(path("distances.csv.partial"), every);
    } catch (const std::exception& e) {
      failed(e.what());
      throw;
    }
  }
  void attach(Simulation& sim) {
    sim.add_observer(&*trajectory_);
    sim.add_observer(&*distances_);
  }
  // metrics.json first, then the recordings get their final names, then the status: whatever
  // fails on the way, failed() takes the folder back to a failed one.
  void complete(const RunResult& r) {
    close();
    release();
    write_file_atomic(path("metrics.json"), r.metrics_json);
    for (const char* name : {"trajectory.csv", "distances.csv"}) {
      std::error_code ec;
      fs::rename(path(std::string(name) + ".partial"), path(name), ec);
      if (ec) throw OutputError("cannot finish " + path(name) + ": " + ec.message());
    }
    status(json{{"status", "complete"}, {"success", r.success}});
  }
  // Never a metrics.json or a final-named recording in a failed folder.
  void failed(const std::string& what) noexcept {
    try {
      close();
    } catch (...) {
    }
    release();
    std::error_code ec;
    fs::remove(path("metrics.json"), ec);
    for (const char* name : {"trajectory.csv", "distances.csv"})
      if (fs::exists(path(name), ec)) fs::rename(path(name), path(std::string(name) + ".partial"), ec);
    try {
      status(json{{"status", "failed"}, {"error", what}});
      write_file_atomic(path("FAILED"), what + "\n");
    } catch (...) {
    }
  }
  // `steps` steps were done (0 .. steps-1 are in the partial recordings).
  void interrupted(int64_t steps) noexcept {
    try {
      close();
      release();
      status(json{{"status", "interrupted"}, {"step", steps}});
    } catch (const std::exception& e) {
      failed(std::string("interrupted after ") + std::to_string(steps) + " steps, then: " + e.what());
    }
  }

 private:
  std::string path(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  void status(const json& j) { write_file_atomic(path("status.json"), j.dump(2) + "\n"); }
  void release() noexcept {
    std::error_code ec;
    fs::remove(path(".space_for_status"), ec);
  }
  void close() {
    if (trajectory_) trajectory_->close();
    if (distances_) distances_->close();
  }
  std::string dir_;
  std::optional<TrajectoryRecorder> trajectory_;
  std::optional<DistanceRecorder> distances_;
};

void check_recording_fits(const LoadedScene& scene, const std::string& dir) {
  const uint64_t need = projected_recording_bytes(scene);
  fs::path probe = fs::absolute(dir);
  while (!probe.empty() && !fs::exists(probe)) probe = probe.parent_path();
  struct statvfs st {};
  // Nothing to measure (or a pseudo file system such as /proc, with no blocks): the writes will tell.
  if (probe.empty() || statvfs(probe.c_str(), &st) != 0 || st.f_blocks == 0) return;
  const uint64_t free_bytes = static_cast<uint64_t>(st.f_bavail) * st.f_frsize;
  if (need > free_bytes)
    throw OutputError("the recording of this run needs at least " + gigabytes(need) + " (" + std::to_string(need) +
                      " bytes: trajectory.csv and distances.csv every output.record_every steps) but " +
                      probe.string() + " has " + gigabytes(free_bytes) +
                      " free; shorten time.duration, raise output.record_every or choose another --out");
}

}  // namespace

std::string reference_csv(const Reference& ref, double dt, double t_end, double* length) {
  std::string csv = "t,px,py,pz,vx,vy,vz\n";
  if (length) *length = 0.0;
  Vec3 prev = length ? ref.sample(0.0).p : Vec3::Zero();
  for (const auto& [t, s] : ref.tabulate(dt, t_end)) {
    csv += format_double(t);
    for (const Vec3* v : {&s.p, &s.v})
      for (int a = 0; a < 3; ++a) {
        csv += ',';
        csv += format_double((*v)[a]);
      }
    csv += "\n";
    if (length) *length += (s.p - prev).norm();
    prev = s.p;
  }
  return csv;
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError("cannot write " + path);
    out << text;
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw OutputError("error writing " + path + " (disk full or file system error)");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) throw OutputError("cannot write " + path + ": " + ec.message());
}

std::string read_file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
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
        for (const char* f : kResultFiles) ours = ours || name == f || name == std::string(f) + ".tmp";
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

uint64_t projected_recording_bytes(const LoadedScene& scene) {
  const Params& s = scene.params;
  const double steps = std::round(s.get_section("time").get_double("duration") / s.get_section("time").get_double("dt"));
  const double rows = std::floor(steps / static_cast<double>(s.get_section("output").get_int("record_every"))) + 2;
  double robots = 0;
  for (const Params& g : s.get_records("groups")) robots += static_cast<double>(g.get_int("count"));
  const double bytes = rows * robots * static_cast<double>(kMinBytesPerRobotRow);
  return bytes >= 1.8e19 ? UINT64_MAX : static_cast<uint64_t>(bytes);
}

namespace {
void stop_commands(Simulation& sim) noexcept {
  try {
    sim.stop_commands();
  } catch (...) {
  }
}

// The steps, then the metrics; the in-memory sink and the caller's observers are attached here.
void fly(Simulation& sim, const RunOptions& options, const std::vector<PluginProvenance>& plugins, RunResult& r) {
  std::optional<MemoryRecorder> memory;
  if (options.keep_trajectory) {
    memory.emplace(r.trajectory, sim.robot_count(), sim.scene().settings().record_every, sim.total_steps());
    sim.add_observer(&*memory);
  }
  for (StepObserver* o : options.observers) sim.add_observer(o);
  sim.start_commands();
  const auto t0 = std::chrono::steady_clock::now();  // the wall time of the run, not of waiting for nodes
  while (sim.step_index() < sim.total_steps()) {
    sim.step();
    if (interrupt_requested()) throw RunInterruptedAt(sim.step_index());
  }
  sim.finish();
  sim.stop_commands();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.metrics = sim.metrics().result(sim, wall);
  r.metrics.plugins = plugins;
  r.metrics_json = to_json(r.metrics);
  r.success = r.metrics.success;
}
}  // namespace

RunResult run_scene(const LoadedScene& scene, const Registry& registry, const RunOptions& options) {
  // An existing result folder and a recording that cannot fit are refused before anything is
  // built; the simulation (plugins, planners, start checks) is built before the folder is
  // touched, so a configuration error leaves no folder behind.
  const bool to_folder = !options.out_dir.empty();
  if (to_folder) {
    check_output_dir(options.out_dir, options.force);
    check_recording_fits(scene, options.out_dir);
  }
  SimulationOptions so;
  so.threads = options.threads;
  so.transport = options.transport;
  so.commands = options.commands;
  so.check_plugins = options.check_plugins;
  Simulation sim(scene, registry, so);
  std::optional<ResultFolder> folder;
  if (to_folder) {
    folder.emplace(options.out_dir, options.force, scene, sim);
    folder->attach(sim);
  }
  RunResult r;
  r.out_dir = options.out_dir;
  try {
    fly(sim, options, scene.plugins, r);
    if (folder) folder->complete(r);
  } catch (const RunInterruptedAt& e) {
    stop_commands(sim);
    if (folder) folder->interrupted(e.steps());
    throw;
  } catch (const std::exception& e) {
    stop_commands(sim);
    if (folder) folder->failed(e.what());
    throw;
  }
  return r;
}

}  // namespace gibbsflock
