// A candidate sampler: the discretised control set of one robot.
#pragma once
#include <Eigen/Core>

#include "gibbsflock/plugin.hpp"

namespace gibbsflock {

class Sampler : public Plugin {
 public:
  static constexpr const char* kKind = "sampler";
  // The most candidates sample() ever writes; the caller sizes its buffer once.
  virtual int capacity() const = 0;
  // Writes candidate controls as columns of `out` (at least capacity() columns)
  // and returns how many it wrote. `u_g` is the heuristic control.
  virtual int sample(const Vec3& u_g, double u_max, Eigen::Ref<Eigen::Matrix3Xd> out) const = 0;
};

}  // namespace gibbsflock
