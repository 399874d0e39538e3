// The plant: the saturated double integrator every robot flies. One model for
// the host, which integrates the robots with it, and for the controllers,
// which predict with it (as Nav2 MPPI's critics share one motion model), so a
// prediction cannot drift from the simulation. Header-only: plugins use it
// without linking the host.
#pragma once
#include "gibbsflock/types.hpp"

namespace gibbsflock {

struct PlantStep {
  RobotState next;
  Vec3 u_saturated;  // the command after |u| <= u_max
  Vec3 u_applied;    // the acceleration actually applied, (v+ - v)/h
};

class Plant {
 public:
  Plant() = default;
  Plant(double u_max, double v_max) : u_max_(u_max), v_max_(v_max) {}
  double u_max() const { return u_max_; }
  double v_max() const { return v_max_; }

  // |u| <= u_max, direction kept.
  Vec3 saturate(const Vec3& u) const {
    const double un = u.norm();
    return un > u_max_ ? Vec3(u * (u_max_ / un)) : u;
  }

  // Holds u for h seconds: saturate |u| <= u_max, then v+ = v + h u scaled to
  // |v+| <= v_max; the position moves with the acceleration actually applied,
  // u_applied = (v+ - v)/h, so p and v stay consistent.
  PlantStep step(const RobotState& x, const Vec3& u, double h) const { return step_saturated(x, saturate(u), h); }

  // The same step for a command already saturated (saturate's result): a
  // command held over many steps is saturated once.
  PlantStep step_saturated(const RobotState& x, const Vec3& u_saturated, double h) const {
    PlantStep s;
    s.u_saturated = u_saturated;
    Vec3 v_next = x.v + h * s.u_saturated;
    const double vn = v_next.norm();
    if (vn > v_max_) v_next *= v_max_ / vn;
    s.u_applied = (v_next - x.v) / h;
    s.next.v = v_next;
    s.next.p = x.p + h * x.v + 0.5 * h * h * s.u_applied;
    return s;
  }

 private:
  double u_max_ = 0.4;
  double v_max_ = 0.3;
};

}  // namespace gibbsflock
