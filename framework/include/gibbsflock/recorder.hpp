// Streams trajectory rows to CSV.
#pragma once
#include <fstream>
#include <string>

#include "gibbsflock/types.hpp"

namespace gibbsflock {

class TrajectoryWriter {
 public:
  explicit TrajectoryWriter(const std::string& path);
  void row(double t, const std::string& group, int id, const RobotState& s, const Vec3& u_cmd, const Vec3& u_applied);
  void close();

 private:
  void append_number(double x);
  std::string path_;
  std::ofstream out_;
  std::string line_;
};

}  // namespace gibbsflock
