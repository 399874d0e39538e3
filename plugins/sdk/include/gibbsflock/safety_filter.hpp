// The hard safety filter on a robot's own candidate controls (docs/algorithm.md,
// "Known weakness and the safety filter"; docs/deviations.md, "Safety in
// crowded crossings"): drops the candidates whose held-input path comes too
// close to a neighbour or an obstacle. Off in the paper.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/clique_cache.hpp"  // GIBBSFLOCK_SDK_LOCAL
#include "gibbsflock/plant.hpp"

namespace gibbsflock {

class GIBBSFLOCK_SDK_LOCAL SafetyFilter {
 public:
  // The fields of its configuration section, bound to its settings.
  static const ParamBindings<SafetyFilter>& bindings();
  // Reads the section; when enabled, a horizon shorter than the scene's dt is an error.
  void configure(const Params& section, double dt);
  bool enabled() const { return enabled_; }
  // The steps of dt the check holds a candidate for (the horizon rounded up to whole steps).
  int steps_for(double dt) const;

  // One call's buffers, leased with the controller's scratch.
  struct Scratch {
    std::vector<double> clearance;  // of each candidate examined
    std::vector<int> threat_robots, threat_static, threat_dynamic;  // indices the filter checks
    // The moving threats' constant-velocity positions at each step of the check, the same for every
    // candidate: step k's block holds the robots', then the dynamic obstacles'.
    Eigen::Matrix3Xd track;
    bool aged = false;  // some threat was heard with an age (its distance is widened)
    // For up to `capacity` candidates (+ the braking one), `members` clique
    // members and `obstacle_points` perceived obstacles, checked over `steps`
    // steps (SafetyFilter::steps_for); only ever grows.
    void reserve(int capacity, size_t members, size_t obstacle_points, int steps);
    void grow_track(int steps);
  };

  // Writes the sampler's candidates for u_g = 0 into the first columns of its
  // argument and returns how many (the uniform fallback).
  using Resample = std::function<int(Eigen::Matrix3Xd&)>;

  // Drops robot i's candidates (the first n columns of u) whose held-input
  // path over the filter horizon, integrated with `plant` and the
  // observation's dt, comes within the safety distance + margin of a
  // constant-velocity prediction of a clique neighbour (2 r_c), a static
  // beta-point (r_c) or a dynamic obstacle (r_c + r_beta), the distance
  // to a heard state of age a widened by u_max (a tau + a^2/2) with
  // age_margin (tau: time ahead in the check). Survivors keep
  // their order. If none survives: fallback uniform replaces the set by
  // `uniform`'s and filters that; braking adds -u_max v/|v| (when |v| > 0) in
  // column n and filters it; best_sampled does neither. If still none
  // survives, the one of largest clearance (lowest index on ties) among the
  // last set examined is kept alone. Returns the new count.
  int apply(const Observation& obs, const Plant& plant, Eigen::Matrix3Xd& u, int n, Scratch& s,
            const Resample& uniform) const;

 private:
  enum class Fallback { kBestSampled, kBraking, kUniform };
  // The filter horizon in whole steps of dt.
  struct Steps {
    double dt;
    int count;
  };
  Steps steps(const Observation& obs) const;
  void select_threats(const Observation& obs, const Steps& st, Scratch& s) const;
  bool may_come_close(const RobotState& self, const Steps& st, const Limits& lim, const Vec3& q, const Vec3& w,
                      double safe, double age) const;
  void predict_threats(const Observation& obs, const Steps& st, Scratch& s) const;
  // Scores columns [from, n) of u. With `exact` false a path stops being followed once it is below
  // the margin (it fails whatever comes later); apply rescores exactly before ranking failures.
  void score(const Observation& obs, const Plant& plant, const Steps& st, const Eigen::Matrix3Xd& u, int from, int n,
             bool exact, Scratch& s) const;
  template <bool kAged>
  double path_clearance(const Observation& obs, const Plant& plant, const Steps& st, const Vec3& u, double stop_below,
                        const Scratch& s) const;
  int keep_passing(Eigen::Matrix3Xd& u, int n, const Scratch& s) const;
  double drift(double age, double tau, const Limits& lim) const;

  bool enabled_ = false;
  double horizon_ = 0.5;
  double margin_ = 0.03;
  bool age_margin_ = true;
  Fallback fallback_ = Fallback::kBestSampled;
};

}  // namespace gibbsflock
