// The trajectory recorder: one CSV row per robot and recorded step, numbers
// written in their shortest round-trip form so identical runs give identical bytes.
#include "gibbsflock/recorder.hpp"

#include <charconv>

namespace gibbsflock {

TrajectoryWriter::TrajectoryWriter(const std::string& path) : path_(path), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  out_ << "t,group,id,px,py,pz,vx,vy,vz,ux_cmd,uy_cmd,uz_cmd,ux,uy,uz\n";
  line_.reserve(512);
}

void TrajectoryWriter::append_number(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  line_.append(buf, r.ptr);
}

void TrajectoryWriter::row(double t, const std::string& group, int id, const RobotState& s, const Vec3& u_cmd,
                           const Vec3& u_applied) {
  line_.clear();
  append_number(t);
  line_ += ',';
  line_ += group;
  line_ += ',';
  line_ += std::to_string(id);
  for (const Vec3* v : {&s.p, &s.v, &u_cmd, &u_applied})
    for (int a = 0; a < 3; ++a) {
      line_ += ',';
      append_number((*v)[a] == 0.0 ? 0.0 : (*v)[a]);  // no "-0"
    }
  line_ += '\n';
  out_ << line_;
}

void TrajectoryWriter::close() {
  out_.flush();
  if (!out_) throw std::runtime_error("error writing " + path_);
  out_.close();
}

}  // namespace gibbsflock
