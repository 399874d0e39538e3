// What a run records, as step observers: the trajectory (CSV in a result
// folder, or in memory) and the per-step distances per safety rule that the
// figures and the replay read (so they never re-implement obstacle geometry).
#pragma once
#include <fstream>
#include <string>
#include <vector>

#include "gibbsflock/step.hpp"
#include "gibbsflock/types.hpp"

namespace gibbsflock {

// Streams rows of numbers to a CSV file in their shortest round-trip form (identical runs give
// identical bytes). A failed write throws OutputError naming the file (a full disk ends the run).
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::string& header);
  void begin_row(double t, const std::string& group, int id);
  void number(double x);  // "-0" is written as 0
  void empty();           // a missing value
  void end_row();
  void close();
  const std::string& path() const { return path_; }

 private:
  void check();
  std::string path_;
  std::ofstream out_;
  std::string line_;
  int64_t rows_ = 0;
};

// A step observer writing one CSV file: rows every `record_every` steps and at the end.
class CsvRecorder : public StepObserver {
 public:
  void close() { csv_.close(); }

 protected:
  CsvRecorder(const std::string& path, const std::string& header, int64_t record_every)
      : csv_(path, header), every_(record_every) {}
  CsvWriter csv_;
  int64_t every_;
};

// trajectory.csv: t, group, id, p, v, u_cmd, u_applied every `record_every` steps, and the final state.
class TrajectoryRecorder : public CsvRecorder {
 public:
  TrajectoryRecorder(const std::string& path, int64_t record_every);
  void on_step(const Simulation& sim, const StepView& step) override;
  void on_finish(const Simulation& sim, std::span<const RobotState> final_states, const Perception& truth) override;
};

// distances.csv: per recorded step and robot, the distances the safety rules judge (from the
// host's own perception): nearest same-group robot within r_s, static clearance, nearest
// other-group robot, nearest moving-obstacle surface (centre distance - its radius). Empty: none in range.
class DistanceRecorder : public CsvRecorder {
 public:
  DistanceRecorder(const std::string& path, int64_t record_every);
  void on_step(const Simulation& sim, const StepView& step) override;
  void on_finish(const Simulation& sim, std::span<const RobotState> final_states, const Perception& truth) override;

 private:
  void rows(const Simulation& sim, double t, std::span<const RobotState> states, const Perception& truth);
};

// The trajectory in memory: row-major (recorded step, robot), as trajectory.csv.
struct Trajectory {
  int robots = 0;
  std::vector<double> t;               // one per recorded step
  std::vector<RobotState> states;      // t.size() x robots
  std::vector<Vec3> u_cmd, u_applied;  // t.size() x robots (zero at the final state)
};

class MemoryRecorder : public StepObserver {
 public:
  MemoryRecorder(Trajectory& out, int robots, int64_t record_every, int64_t total_steps);
  void on_step(const Simulation& sim, const StepView& step) override;
  void on_finish(const Simulation& sim, std::span<const RobotState> final_states, const Perception& truth) override;

 private:
  Trajectory& out_;
  int64_t every_;
};

}  // namespace gibbsflock
