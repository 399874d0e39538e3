// The recorders: CSV rows written in their shortest round-trip form so
// identical runs give identical bytes, and the in-memory trajectory.
#include "gibbsflock/recorder.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>

#include "gibbsflock/errors.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock {

CsvWriter::CsvWriter(const std::string& path, const std::string& header)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) throw OutputError("cannot write " + path + ": " + std::strerror(errno));
  out_ << header << '\n';
  line_.reserve(512);
  check();
}

void CsvWriter::begin_row(double t, const std::string& group, int id) {
  line_.clear();
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, t);
  line_.append(buf, r.ptr);
  line_ += ',';
  line_ += group;
  line_ += ',';
  line_ += std::to_string(id);
}

void CsvWriter::number(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x == 0.0 ? 0.0 : x);
  line_ += ',';
  line_.append(buf, r.ptr);
}

void CsvWriter::empty() { line_ += ','; }

void CsvWriter::end_row() {
  line_ += '\n';
  out_ << line_;
  // The stream buffers: a full disk shows up within a buffer's worth of rows.
  if (++rows_ % 256 == 0) check();
}

void CsvWriter::check() {
  if (!out_) throw OutputError("error writing " + path_ + " (disk full or file system error)");
}

void CsvWriter::close() {
  if (!out_.is_open()) return;
  out_.flush();
  check();
  out_.close();
  if (!out_) throw OutputError("error writing " + path_ + " (disk full or file system error)");
}

namespace {
void state_row(CsvWriter& csv, const RobotState& s, const Vec3& u_cmd, const Vec3& u_applied) {
  for (const Vec3* v : {&s.p, &s.v, &u_cmd, &u_applied})
    for (int a = 0; a < 3; ++a) csv.number((*v)[a]);
  csv.end_row();
}
}  // namespace

TrajectoryRecorder::TrajectoryRecorder(const std::string& path, int64_t record_every)
    : CsvRecorder(path, "t,group,id,px,py,pz,vx,vy,vz,ux_cmd,uy_cmd,uz_cmd,ux,uy,uz", record_every) {}

void TrajectoryRecorder::on_step(const Simulation& sim, const StepView& step) {
  if (step.step % every_ != 0) return;
  for (int i = 0; i < sim.robot_count(); ++i) {
    const size_t ui = static_cast<size_t>(i);
    csv_.begin_row(step.t, sim.scene().group_of_robot(i).name, i);
    state_row(csv_, step.before[ui], step.u_cmd[ui], step.u_applied[ui]);
  }
}

void TrajectoryRecorder::on_finish(const Simulation& sim, std::span<const RobotState> final_states, const Perception& truth) {
  for (int i = 0; i < sim.robot_count(); ++i) {
    csv_.begin_row(truth.t, sim.scene().group_of_robot(i).name, i);
    state_row(csv_, final_states[static_cast<size_t>(i)], Vec3::Zero(), Vec3::Zero());
  }
}

DistanceRecorder::DistanceRecorder(const std::string& path, int64_t record_every)
    : CsvRecorder(path, "t,group,id,nearest_neighbour,static_clearance,nearest_other_robot,moving_clearance",
                  record_every) {}

void DistanceRecorder::rows(const Simulation& sim, double t, std::span<const RobotState> states, const Perception& truth) {
  auto value = [&](double d) {
    if (d == std::numeric_limits<double>::infinity()) csv_.empty();
    else csv_.number(d);
  };
  constexpr double kNone = std::numeric_limits<double>::infinity();
  for (int i = 0; i < sim.robot_count(); ++i) {
    const size_t ui = static_cast<size_t>(i);
    const Vec3& p = states[ui].p;
    double nn = kNone, other = kNone, moving = kNone;
    for (int j : truth.neighbours[ui]) nn = std::min(nn, (states[static_cast<size_t>(j)].p - p).norm());
    for (const BetaPoint& b : truth.obstacles[ui]) {
      if (!b.dynamic) continue;
      const double d = (b.p - p).norm();
      if (b.source < 0) other = std::min(other, d);
      else moving = std::min(moving, d - b.radius);
    }
    csv_.begin_row(t, sim.scene().group_of_robot(i).name, i);
    value(nn);
    value(truth.clearance[ui]);
    value(other);
    value(moving);
    csv_.end_row();
  }
}

void DistanceRecorder::on_step(const Simulation& sim, const StepView& step) {
  if (step.step % every_ == 0) rows(sim, step.t, step.before, *step.truth);
}

void DistanceRecorder::on_finish(const Simulation& sim, std::span<const RobotState> final_states, const Perception& truth) {
  rows(sim, truth.t, final_states, truth);
}

MemoryRecorder::MemoryRecorder(Trajectory& out, int robots, int64_t record_every, int64_t total_steps)
    : out_(out), every_(record_every) {
  out_ = Trajectory{};
  out_.robots = robots;
  const size_t rows = static_cast<size_t>(total_steps / record_every + 2);
  out_.t.reserve(rows);
  out_.states.reserve(rows * static_cast<size_t>(robots));
  out_.u_cmd.reserve(rows * static_cast<size_t>(robots));
  out_.u_applied.reserve(rows * static_cast<size_t>(robots));
}

void MemoryRecorder::on_step(const Simulation& sim, const StepView& step) {
  if (step.step % every_ != 0) return;
  out_.t.push_back(step.t);
  out_.states.insert(out_.states.end(), step.before.begin(), step.before.end());
  out_.u_cmd.insert(out_.u_cmd.end(), step.u_cmd.begin(), step.u_cmd.end());
  out_.u_applied.insert(out_.u_applied.end(), step.u_applied.begin(), step.u_applied.end());
  (void)sim;
}

void MemoryRecorder::on_finish(const Simulation& sim, std::span<const RobotState> final_states, const Perception& truth) {
  out_.t.push_back(truth.t);
  out_.states.insert(out_.states.end(), final_states.begin(), final_states.end());
  out_.u_cmd.resize(out_.states.size(), Vec3::Zero());
  out_.u_applied.resize(out_.states.size(), Vec3::Zero());
  (void)sim;
}

}  // namespace gibbsflock
