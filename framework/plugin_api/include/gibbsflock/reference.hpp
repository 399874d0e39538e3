// A group's reference state x_r(t) = [p_r(t); v_r(t)].
#pragma once
#include "gibbsflock/plugin.hpp"

namespace gibbsflock {

class Reference : public Plugin {
 public:
  static constexpr const char* kKind = "reference";
  virtual ReferenceSample sample(double t) const = 0;
  // Time at which the reference reaches its end and holds (infinity if never).
  virtual double end_time() const = 0;
  // Optional: the path as sampled points (t, p, v) for `plan` and figures.
  virtual std::vector<std::pair<double, ReferenceSample>> tabulate(double dt, double t_end) const;
};

}  // namespace gibbsflock
