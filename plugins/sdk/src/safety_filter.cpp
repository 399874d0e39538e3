#include "gibbsflock/safety_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "gibbsflock/scratch_pool.hpp"  // grow

namespace gibbsflock {

const ParamBindings<SafetyFilter>& SafetyFilter::bindings() {
  const double inf = std::numeric_limits<double>::infinity();
  static const ParamBindings<SafetyFilter> b{
      {ParamSpec::boolean("enabled", false, "drop own candidates whose held-input path comes too close"),
       &SafetyFilter::enabled_},
      {ParamSpec::positive("horizon", 0.5, "s", "how long the candidate is held for the check"), &SafetyFilter::horizon_},
      {ParamSpec::real("margin", 0.03, "m", 0.0, inf, "extra distance beyond the safety distance"),
       &SafetyFilter::margin_},
      {ParamSpec::boolean("age_margin", true,
                          "widen the safety distance to a heard state of age a by u_max (a t + a^2/2) at time t "
                          "of the check: how far it may have left its constant-velocity extrapolation since it "
                          "was measured (0 with exact sensing)"),
       &SafetyFilter::age_margin_},
      {ParamSpec::choice("fallback", "best_sampled", {"best_sampled", "braking", "uniform"},
                         "when no sampled candidate passes: best_sampled keeps the sampled candidate of "
                         "largest clearance (docs/algorithm.md); braking also tries full braking -u_max v/|v|; "
                         "uniform filters the sampler's set for u_g = 0 instead (heuristic_cone, uniform: "
                         "the full grid). If still none passes, the one of largest clearance is kept"),
       [](SafetyFilter& f, const std::string& fallback) {
         f.fallback_ = fallback == "uniform"   ? Fallback::kUniform
                       : fallback == "braking" ? Fallback::kBraking
                                               : Fallback::kBestSampled;
       }},
  };
  return b;
}

void SafetyFilter::configure(const Params& section, double dt) {
  bindings().apply(section, *this);
  if (enabled_ && horizon_ < dt - 1e-12) {
    std::ostringstream msg;
    msg << "the safety filter's horizon (" << horizon_ << " s) is shorter than time.dt (" << dt
        << " s); it checks whole steps, so use at least dt";
    section.fail("horizon", msg.str());
  }
}

void SafetyFilter::Scratch::reserve(int capacity, size_t members, size_t obstacle_points) {
  grow(clearance, static_cast<size_t>(capacity) + 1);
  if (threat_robots.capacity() < members) threat_robots.reserve(std::max(members, 2 * threat_robots.capacity()));
  if (threat_obstacles.capacity() < obstacle_points)
    threat_obstacles.reserve(std::max(obstacle_points, 2 * threat_obstacles.capacity()));
}

int SafetyFilter::apply(const Observation& obs, const Plant& plant, Eigen::Matrix3Xd& u, int n, Scratch& s,
                        const Resample& uniform) const {
  const Steps st = steps(obs);
  select_threats(obs, st, s);
  score(obs, plant, st, u, 0, n, s);
  int kept = keep_passing(u, n, s);
  if (kept == 0 && fallback_ == Fallback::kUniform) {
    n = uniform(u);
    score(obs, plant, st, u, 0, n, s);
    kept = keep_passing(u, n, s);
  } else if (kept == 0 && fallback_ == Fallback::kBraking) {
    const Vec3& v = obs.clique[0].state.v;
    const double speed = v.norm();
    if (speed > 1e-9) {
      u.col(n) = (-obs.limits.u_max / speed) * v;
      score(obs, plant, st, u, n, n + 1, s);
      kept = keep_passing(u, ++n, s);
    }
  }
  if (kept > 0) return kept;
  int best = 0;
  for (int m = 1; m < n; ++m)
    if (s.clearance[static_cast<size_t>(m)] > s.clearance[static_cast<size_t>(best)]) best = m;
  u.col(0) = u.col(best);
  return 1;
}

SafetyFilter::Steps SafetyFilter::steps(const Observation& obs) const {
  const double dt = obs.dt > 0.0 ? obs.dt : 0.05;
  return {dt, std::max(1, static_cast<int>(std::ceil(horizon_ / dt - 1e-9)))};
}

// The neighbours and obstacles that could bring some candidate's path
// within the margin. Robot i moves at most T max(v_max, |v|) in the filter
// horizon T, a neighbour or moving obstacle T |v_o|; whatever starts farther
// apart than that plus the safety distance and the margin (and 1e-9 m for
// rounding) passes every candidate, so leaving it out changes no decision:
// a passing candidate still passes, and a failing one's clearance (what the
// fallback ranks) is a minimum over threats only. It saves most of the work.
void SafetyFilter::select_threats(const Observation& obs, const Steps& st, Scratch& s) const {
  const Agent& self = obs.clique[0];
  const Limits& lim = obs.limits;
  const double reach = st.count * st.dt;
  const double own = reach * std::max(lim.v_max, self.state.v.norm()) * (1.0 + 1e-12);
  const double slack = margin_ + 1e-9;
  s.threat_robots.clear();
  s.threat_obstacles.clear();
  s.aged = false;
  for (size_t j = 1; j < obs.clique.size(); ++j) {
    const Agent& o = obs.clique[j];
    const double widen = drift(o.age, reach, lim);
    if ((self.state.p - o.state.p).norm() - own - reach * o.state.v.norm() - (2.0 * lim.radius + widen) < slack) {
      s.threat_robots.push_back(static_cast<int>(j));
      s.aged = s.aged || widen > 0.0;
    }
  }
  for (size_t k = 0; k < self.obstacles.size(); ++k) {
    const BetaPoint& b = self.obstacles[k];
    const double widen = b.dynamic ? drift(b.age, reach, lim) : 0.0;
    const double safe = b.dynamic ? lim.radius + b.radius + widen : lim.radius;
    const double moves = b.dynamic ? reach * b.v.norm() : 0.0;
    if ((self.state.p - b.p).norm() - own - moves - safe < slack) {
      s.threat_obstacles.push_back(static_cast<int>(k));
      s.aged = s.aged || widen > 0.0;
    }
  }
}

void SafetyFilter::score(const Observation& obs, const Plant& plant, const Steps& st, const Eigen::Matrix3Xd& u,
                         int from, int n, Scratch& s) const {
  for (int m = from; m < n; ++m) s.clearance[static_cast<size_t>(m)] = clearance(obs, plant, st, u.col(m), s);
}

// The least distance beyond the safety distance along robot i's path with u
// held for the filter horizon, against constant-velocity predictions of the
// threatening neighbours (2 r_c) and dynamic obstacles (r_c + r_beta) and the
// static beta-points (r_c). Without heard ages (exact sensing) the path is
// scored without the age terms: the same numbers, fewer instructions.
double SafetyFilter::clearance(const Observation& obs, const Plant& plant, const Steps& st, const Vec3& u,
                               const Scratch& s) const {
  return s.aged ? path_clearance<true>(obs, plant, st, u, s) : path_clearance<false>(obs, plant, st, u, s);
}

template <bool kAged>
double SafetyFilter::path_clearance(const Observation& obs, const Plant& plant, const Steps& st, const Vec3& u,
                                    const Scratch& s) const {
  const Agent& self = obs.clique[0];
  const Limits& lim = obs.limits;
  RobotState x = self.state;
  const Vec3& p = x.p;
  double c = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= st.count; ++k) {
    x = plant.step(x, u, st.dt).next;  // the host's own plant
    const double tau = k * st.dt;
    for (int j : s.threat_robots) {
      const Agent& o = obs.clique[static_cast<size_t>(j)];
      double d = (p - (o.state.p + tau * o.state.v)).norm() - 2.0 * lim.radius;
      if constexpr (kAged) d -= drift(o.age, tau, lim);
      c = std::min(c, d);
    }
    for (int kb : s.threat_obstacles) {
      const BetaPoint& b = self.obstacles[static_cast<size_t>(kb)];
      const Vec3 q = b.dynamic ? Vec3(b.p + tau * b.v) : b.p;
      double safe = b.dynamic ? lim.radius + b.radius : lim.radius;
      if constexpr (kAged) safe += b.dynamic ? drift(b.age, tau, lim) : 0.0;
      c = std::min(c, (p - q).norm() - safe);
    }
  }
  return c;
}

// A state measured `age` ago, extrapolated at constant velocity, may be off by
// up to u_max (age tau + age^2 / 2) at tau after now if it accelerated at u_max
// since: the part of the uncertainty that the delay adds (0 for exact states).
double SafetyFilter::drift(double age, double tau, const Limits& lim) const {
  if (!age_margin_ || !(age > 0.0)) return 0.0;
  return lim.u_max * (age * tau + 0.5 * age * age);
}

// Moves the candidates among the first n columns whose clearance passes the
// margin to the front, in order, and returns how many; none passing leaves
// all as is.
int SafetyFilter::keep_passing(Eigen::Matrix3Xd& u, int n, const Scratch& s) const {
  int kept = 0;
  for (int m = 0; m < n; ++m)
    if (s.clearance[static_cast<size_t>(m)] >= margin_) u.col(kept++) = u.col(m);
  return kept;
}

}  // namespace gibbsflock
