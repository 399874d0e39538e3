#include "gibbsflock/safety_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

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

void SafetyFilter::Scratch::reserve(int capacity, size_t members, size_t obstacle_points, int steps) {
  grow(clearance, static_cast<size_t>(capacity) + 1);
  for (auto [list, size] : {std::pair{&threat_robots, members}, std::pair{&threat_static, obstacle_points},
                            std::pair{&threat_dynamic, obstacle_points}})
    if (list->capacity() < size) list->reserve(std::max(size, 2 * list->capacity()));
  grow_track(steps);
}

// Sized for the most threats the lists hold without growing, so that it grows with them, not per call.
void SafetyFilter::Scratch::grow_track(int steps) {
  const size_t most = threat_robots.capacity() + threat_dynamic.capacity();
  grow(track, static_cast<Eigen::Index>(most) * steps);
}

int SafetyFilter::apply(const Observation& obs, const Plant& plant, Eigen::Matrix3Xd& u, int n, Scratch& s,
                        const Resample& uniform) const {
  const Steps st = steps(obs);
  select_threats(obs, st, s);
  if (s.threat_robots.empty() && s.threat_static.empty() && s.threat_dynamic.empty()) return n;  // all pass
  score(obs, plant, st, u, 0, n, false, s);
  int kept = keep_passing(u, n, s);
  if (kept == 0 && fallback_ == Fallback::kUniform) {
    n = uniform(u);
    score(obs, plant, st, u, 0, n, false, s);
    kept = keep_passing(u, n, s);
  } else if (kept == 0 && fallback_ == Fallback::kBraking) {
    const Vec3& v = obs.clique[0].state.v;
    const double speed = v.norm();
    if (speed > 1e-9) {
      u.col(n) = (-obs.limits.u_max / speed) * v;
      score(obs, plant, st, u, n, n + 1, false, s);
      kept = keep_passing(u, ++n, s);
    }
  }
  if (kept > 0) return kept;
  score(obs, plant, st, u, 0, n, true, s);  // none passes: the whole paths rank the failures
  int best = 0;
  for (int m = 1; m < n; ++m)
    if (s.clearance[static_cast<size_t>(m)] > s.clearance[static_cast<size_t>(best)]) best = m;
  u.col(0) = u.col(best);
  return 1;
}

SafetyFilter::Steps SafetyFilter::steps(const Observation& obs) const {
  const double dt = obs.dt > 0.0 ? obs.dt : 0.05;
  return {dt, steps_for(dt)};
}

int SafetyFilter::steps_for(double dt) const {
  return std::max(1, static_cast<int>(std::ceil(horizon_ / dt - 1e-9)));
}

// The neighbours and obstacles that could bring some candidate's path
// within the margin. Robot i moves at most T max(v_max, |v|) in the filter
// horizon T, a neighbour or moving obstacle T |v_o|; whatever starts farther
// apart than that plus the safety distance and the margin (and 1e-9 m for
// rounding) passes every candidate, so leaving it out changes no decision:
// a passing candidate still passes, and a failing one's clearance (what the
// fallback ranks) is a minimum over threats only. may_come_close then drops
// what the relative motion keeps away (a flock mate flying alongside).
void SafetyFilter::select_threats(const Observation& obs, const Steps& st, Scratch& s) const {
  const Agent& self = obs.clique[0];
  const Limits& lim = obs.limits;
  const double reach = st.count * st.dt;
  const double own = reach * std::max(lim.v_max, self.state.v.norm()) * (1.0 + 1e-12);
  const double slack = margin_ + 1e-9;
  s.threat_robots.clear();
  s.threat_static.clear();
  s.threat_dynamic.clear();
  s.aged = false;
  for (size_t j = 1; j < obs.clique.size(); ++j) {
    const Agent& o = obs.clique[j];
    const double widen = drift(o.age, reach, lim);
    if ((self.state.p - o.state.p).norm() - own - reach * o.state.v.norm() - (2.0 * lim.radius + widen) < slack &&
        may_come_close(self.state, st, lim, o.state.p, o.state.v, 2.0 * lim.radius, o.age)) {
      s.threat_robots.push_back(static_cast<int>(j));
      s.aged = s.aged || widen > 0.0;
    }
  }
  for (size_t k = 0; k < self.obstacles.size(); ++k) {
    const BetaPoint& b = self.obstacles[k];
    const double widen = b.dynamic ? drift(b.age, reach, lim) : 0.0;
    const double safe = b.dynamic ? lim.radius + b.radius : lim.radius;
    const Vec3 v = b.dynamic ? b.v : Vec3::Zero();
    if ((self.state.p - b.p).norm() - own - reach * v.norm() - (safe + widen) < slack &&
        may_come_close(self.state, st, lim, b.p, v, safe, b.dynamic ? b.age : 0.0)) {
      (b.dynamic ? s.threat_dynamic : s.threat_static).push_back(static_cast<int>(k));
      s.aged = s.aged || widen > 0.0;
    }
  }
  predict_threats(obs, st, s);
}

// Whether some candidate's path may come within safe + margin of q + tau w
// at a step of the check. Held for k steps of h, any candidate leaves the
// constant-velocity path p + tau v by at most u_max tau^2 / 2: the applied
// acceleration never exceeds u_max, since the speed limit scales v + h u back
// onto the ball |v| <= v_max, a projection, which moves it no farther than h u
// when v is inside the ball. (Outside it, as can only come from a state the
// plant did not make, nothing is dropped.)
bool SafetyFilter::may_come_close(const RobotState& self, const Steps& st, const Limits& lim, const Vec3& q,
                                  const Vec3& w, double safe, double age) const {
  if (self.v.norm() > lim.v_max) return true;
  const Vec3 dp = self.p - q, dv = self.v - w;
  const double half_u = 0.5 * lim.u_max * (1.0 + 1e-12), slack = margin_ + 1e-9;
  for (int k = 1; k <= st.count; ++k) {
    const double tau = k * st.dt;
    if ((dp + tau * dv).norm() - half_u * tau * tau - safe - drift(age, tau, lim) < slack) return true;
  }
  return false;
}

void SafetyFilter::predict_threats(const Observation& obs, const Steps& st, Scratch& s) const {
  s.grow_track(st.count);
  Eigen::Index col = 0;
  for (int k = 1; k <= st.count; ++k) {
    const double tau = k * st.dt;
    for (int j : s.threat_robots) {
      const RobotState& o = obs.clique[static_cast<size_t>(j)].state;
      s.track.col(col++) = o.p + tau * o.v;
    }
    for (int kb : s.threat_dynamic) {
      const BetaPoint& b = obs.clique[0].obstacles[static_cast<size_t>(kb)];
      s.track.col(col++) = b.p + tau * b.v;
    }
  }
}

void SafetyFilter::score(const Observation& obs, const Plant& plant, const Steps& st, const Eigen::Matrix3Xd& u,
                         int from, int n, bool exact, Scratch& s) const {
  const double stop_below = exact ? -std::numeric_limits<double>::infinity() : margin_;
  for (int m = from; m < n; ++m)
    s.clearance[static_cast<size_t>(m)] = s.aged ? path_clearance<true>(obs, plant, st, u.col(m), stop_below, s)
                                                 : path_clearance<false>(obs, plant, st, u.col(m), stop_below, s);
}

// The least distance beyond the safety distance along robot i's path with u
// held for the filter horizon, against constant-velocity predictions of the
// threatening neighbours (2 r_c) and dynamic obstacles (r_c + r_beta) and the
// static beta-points (r_c); returned as soon as it is below `stop_below`.
// Without heard ages (exact sensing) the age terms are left out, and the
// nearest neighbour and the nearest static point are found by squared
// distance with one square root each: sqrt and the subtraction of a common
// safety distance are monotone, so the minimum is the same number.
template <bool kAged>
double SafetyFilter::path_clearance(const Observation& obs, const Plant& plant, const Steps& st, const Vec3& u,
                                    double stop_below, const Scratch& s) const {
  const Agent& self = obs.clique[0];
  const Limits& lim = obs.limits;
  const double inf = std::numeric_limits<double>::infinity();
  const Vec3 u_saturated = plant.saturate(u);
  const size_t robots = s.threat_robots.size(), dynamic = s.threat_dynamic.size();
  RobotState x = self.state;
  const Vec3& p = x.p;
  double c = inf;
  const double* q = s.track.data();  // step k's predicted threat positions, 3 doubles each
  for (int k = 1; k <= st.count; ++k) {
    x = plant.step_saturated(x, u_saturated, st.dt).next;  // the host's own plant
    const double tau = k * st.dt;
    double robots2 = inf, static2 = inf;  // squared distances (exact sensing)
    for (size_t j = 0; j < robots; ++j, q += 3) {
      const double d2 = (p - Eigen::Map<const Vec3>(q)).squaredNorm();
      if constexpr (kAged) {
        const double age = obs.clique[static_cast<size_t>(s.threat_robots[j])].age;
        c = std::min(c, std::sqrt(d2) - 2.0 * lim.radius - drift(age, tau, lim));
      } else {
        robots2 = std::min(robots2, d2);
      }
    }
    for (int kb : s.threat_static)
      static2 = std::min(static2, (p - self.obstacles[static_cast<size_t>(kb)].p).squaredNorm());
    for (size_t j = 0; j < dynamic; ++j, q += 3) {
      const BetaPoint& b = self.obstacles[static_cast<size_t>(s.threat_dynamic[j])];
      double safe = lim.radius + b.radius;
      if constexpr (kAged) safe += drift(b.age, tau, lim);
      c = std::min(c, (p - Eigen::Map<const Vec3>(q)).norm() - safe);
    }
    if (robots2 < inf) c = std::min(c, std::sqrt(robots2) - 2.0 * lim.radius);
    if (static2 < inf) c = std::min(c, std::sqrt(static2) - lim.radius);
    if (c < stop_below) return c;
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
