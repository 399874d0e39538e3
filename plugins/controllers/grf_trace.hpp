// grf_predictive's debug trace (option `trace`): for the calls of a window of
// steps, one JSON line per robot with everything that decided its control —
// every own candidate's energy split by term (each unary energy, the expected
// pairwise energy per neighbour under the converged marginals), its predicted
// state, its clearance to every perceived obstacle at t + H and along a longer
// held-input look-ahead, the marginal q; the heuristic split by energy; each
// dynamic obstacle's risk sector at t; every member's marginal summary.
// Written only when trace.file is set; the controls are the same either way.
// A debugging aid: scripts/first_violation.py reads it.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <numbers>
#include <span>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/clique_model.hpp"
#include "gibbsflock/energy.hpp"
#include "gibbsflock/mean_field.hpp"
#include "gibbsflock/plant.hpp"

namespace gibbsflock {

struct GrfTrace {
  std::string file;  // empty: no trace
  int64_t from_step = 0, to_step = -1;  // inclusive window (to_step < 0: to the end)
  double k_delta = 0.5;  // for the sector labels only (obstacle_direction's k_delta)
  double look_ahead = 1.0;  // s: candidate held this long for the look-ahead clearance

  static const ParamBindings<GrfTrace>& bindings() {
    static const ParamBindings<GrfTrace> b{
        {ParamSpec::string("file", "", "JSON-lines file the trace is appended to (empty: no trace)"), &GrfTrace::file},
        {ParamSpec::integer("from_step", 0, 0, int64_t{1} << 40, "first traced step").not_tunable(),
         &GrfTrace::from_step},
        {ParamSpec::integer("to_step", -1, -1, int64_t{1} << 40, "last traced step (-1: to the end)").not_tunable(),
         &GrfTrace::to_step},
        {ParamSpec::positive("k_delta", 0.5, "", "risk-sector coefficient used to label sectors in the trace")
             .not_tunable(),
         &GrfTrace::k_delta},
        {ParamSpec::positive("look_ahead", 1.0, "s", "how long a candidate is held for the look-ahead clearance")
             .not_tunable(),
         &GrfTrace::look_ahead},
    };
    return b;
  }
  bool active(int64_t step) const { return !file.empty() && step >= from_step && (to_step < 0 || step <= to_step); }
};

namespace grf_trace {

inline void put(std::ostream& o, const Vec3& v) { o << '[' << v.x() << ',' << v.y() << ',' << v.z() << ']'; }

// Risk sector of obstacle b for a robot at (p, v) (the paper's Fig. 2):
// I inside theta_I, III between theta_I and theta_III, IV outside, "away"
// when not closing.
inline void put_threat(std::ostream& o, const Vec3& p, const Vec3& v, const BetaPoint& b, double r_c, double k_delta) {
  const Vec3 pib = p - b.p, vib = v - b.v;
  const double d = pib.norm(), dv = vib.norm(), r_sum = b.radius + r_c;
  const double closing = dv > 1e-12 && d > 1e-12 ? -pib.dot(vib) / d : 0.0;
  const double theta = dv > 1e-12 && d > 1e-12 ? std::acos(std::clamp(-pib.dot(vib) / (d * dv), -1.0, 1.0)) : 0.0;
  const double th1 = std::asin(std::min(1.0, r_sum / d)), th3 = std::asin(std::min(1.0, (1 + k_delta) * r_sum / d));
  const double z = d * std::sin(theta) / ((1 + k_delta) * r_sum);
  const char* sector = closing <= 0 ? "away" : theta < th1 ? "I" : theta < th3 ? "III" : "IV";
  o << "{\"p\":";
  put(o, b.p);
  o << ",\"v\":";
  put(o, b.v);
  o << ",\"dynamic\":" << (b.dynamic ? 1 : 0) << ",\"r\":" << b.radius << ",\"d\":" << d << ",\"closing\":" << closing
    << ",\"theta\":" << theta << ",\"theta_I\":" << th1 << ",\"theta_III\":" << th3 << ",\"z\":" << z
    << ",\"sector\":\"" << sector << "\"}";
}

// Smallest clearance (distance minus the safety distance) of a held candidate
// to the obstacles (constant velocity) over `steps` steps of dt.
inline double look_clearance(const Plant& plant, RobotState x, const Vec3& u, std::span<const BetaPoint> obstacles,
                             double r_c, double dt, int steps) {
  double best = 1e9;
  for (int k = 1; k <= steps; ++k) {
    x = plant.step(x, u, dt).next;
    for (const BetaPoint& b : obstacles) best = std::min(best, (x.p - (b.p + k * dt * b.v)).norm() - (b.radius + r_c));
  }
  return best;
}

struct TraceInput {
  const Observation& obs;
  const Plant& plant;
  double horizon;
  ReferenceSample predicted;  // x_r(t + H)
  const CliqueModel& model;
  const MeanField& mf;
  std::span<const Energy* const> energies;
  const GrfTrace& settings;
};

inline void put_members(std::ostream& o, const TraceInput& in) {
  o << ",\"members\":[";
  for (int h = 0; h < in.model.size(); ++h) {
    const Agent& a = in.obs.clique[static_cast<size_t>(h)];
    const auto q = in.mf.belief(h);
    double entropy = 0;
    for (Eigen::Index m = 0; m < q.size(); ++m) entropy -= q[m] > 0 ? q[m] * std::log(q[m]) : 0.0;
    o << (h ? "," : "") << "{\"id\":" << a.id << ",\"p\":";
    put(o, a.state.p);
    o << ",\"v\":";
    put(o, a.state.v);
    o << ",\"u_g\":";
    put(o, in.model.block(h).u_g);
    o << ",\"count\":" << q.size() << ",\"argmax\":" << in.mf.argmax(h) << ",\"q_max\":" << q.maxCoeff()
      << ",\"entropy\":" << entropy << '}';
  }
  o << ']';
}

// Robot i's heuristic split by energy (recomputed from its clique-mates within r_s).
inline void put_heuristic(std::ostream& o, const TraceInput& in, std::span<const RobotState> neighbours) {
  const HeuristicInput hin{in.obs.clique[0], neighbours, in.obs.reference->sample(in.obs.t), in.obs.limits};
  o << ",\"heuristic\":{";
  for (size_t k = 0; k < in.energies.size(); ++k) {
    HeuristicSum s;
    in.energies[k]->add_heuristic(hin, s);
    o << (k ? "," : "") << '"' << in.energies[k]->instance_name() << "\":";
    put(o, s.total);
  }
  o << '}';
}

inline void put_candidates(std::ostream& o, const TraceInput& in) {
  const Agent& self = in.obs.clique[0];
  const MemberBlock& blk = in.model.block(0);
  const int n = blk.count, c = in.model.size();
  const double r_c = in.obs.limits.radius;
  std::vector<BetaPoint> moved(self.obstacles.begin(), self.obstacles.end());
  for (BetaPoint& b : moved)
    if (b.dynamic) b.p += in.horizon * b.v;
  const UnaryInput uin{self, moved, in.predicted, in.horizon, blk.u_g, blk.u_avoid, in.obs.limits};
  std::vector<Eigen::VectorXd> terms;
  for (const Energy* e : in.energies) {
    Eigen::VectorXd phi = Eigen::VectorXd::Zero(n);
    if (!e->is_pairwise()) e->add_unary(uin, blk.positions(), blk.velocities(), phi);
    terms.push_back(phi);
  }
  std::vector<Eigen::VectorXd> pair(static_cast<size_t>(c));  // expected pairwise energy, per neighbour
  for (int j = 1; j < c; ++j) {
    const int k = in.mf.pair_index(0, j);
    if (k < 0) continue;
    const auto psi = in.mf.pairwise(k);
    pair[static_cast<size_t>(j)] = in.mf.pair_first(k) == 0 ? Eigen::VectorXd(psi * in.mf.belief(j))
                                                             : Eigen::VectorXd(psi.transpose() * in.mf.belief(j));
  }
  const double dt = in.obs.dt > 0 ? in.obs.dt : 0.05;
  const int steps = std::max(1, static_cast<int>(std::lround(in.settings.look_ahead / dt)));
  o << ",\"cands\":[";
  for (int m = 0; m < n; ++m) {
    o << (m ? "," : "") << "{\"u\":";
    put(o, blk.controls().col(m));
    o << ",\"pp\":";
    put(o, blk.positions().col(m));
    o << ",\"pv\":";
    put(o, blk.velocities().col(m));
    o << ",\"unary\":{";
    for (size_t k = 0; k < in.energies.size(); ++k)
      o << (k ? "," : "") << '"' << in.energies[k]->instance_name() << "\":" << terms[k][m];
    o << "},\"pair\":{";
    bool first = true;
    for (int j = 1; j < c; ++j)
      if (pair[static_cast<size_t>(j)].size() > 0) {
        o << (first ? "" : ",") << '"' << in.obs.clique[static_cast<size_t>(j)].id << "\":" << pair[static_cast<size_t>(j)][m];
        first = false;
      }
    double clear_h = 1e9;
    for (const BetaPoint& b : moved) clear_h = std::min(clear_h, (blk.positions().col(m) - b.p).norm() - (b.radius + r_c));
    double clear_nb = 1e9;  // to the neighbours' most probable predicted positions
    for (int j = 1; j < c; ++j)
      clear_nb = std::min(clear_nb, (blk.positions().col(m) - in.model.block(j).positions().col(in.mf.argmax(j))).norm() -
                                        2 * r_c);
    o << "},\"unary_total\":" << blk.unary()[m] << ",\"q\":" << in.mf.belief(0)[m] << ",\"clear_H\":" << clear_h
      << ",\"clear_look\":" << look_clearance(in.plant, self.state, blk.controls().col(m), self.obstacles, r_c, dt, steps)
      << ",\"clear_nb_H\":" << clear_nb << '}';
  }
  o << ']';
}

// One JSON line for robot i's call, appended to settings.file (calls of
// several threads are serialised; run with --threads 1 for a stable order).
inline void write(const TraceInput& in, std::span<const RobotState> neighbours) {
  std::ostringstream o;
  o.precision(9);
  const Agent& self = in.obs.clique[0];
  o << "{\"step\":" << in.obs.step << ",\"t\":" << in.obs.t << ",\"id\":" << self.id << ",\"best\":"
    << in.mf.argmax(0) << ",\"u_g\":";
  put(o, in.model.block(0).u_g);
  o << ",\"u_avoid\":";
  put(o, in.model.block(0).u_avoid);
  o << ",\"ref\":";
  put(o, in.predicted.p);
  o << ",\"ref_v\":";
  put(o, in.predicted.v);
  put_members(o, in);
  put_heuristic(o, in, neighbours);
  o << ",\"threats\":[";
  bool first = true;
  for (const BetaPoint& b : self.obstacles) {
    o << (first ? "" : ",");
    put_threat(o, self.state.p, self.state.v, b, in.obs.limits.radius, in.settings.k_delta);
    first = false;
  }
  o << ']';
  put_candidates(o, in);
  o << "}\n";
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  std::ofstream f(in.settings.file, std::ios::app);
  f << o.str();
  if (!f) throw std::runtime_error("trace: cannot append to " + in.settings.file);
}

}  // namespace grf_trace
}  // namespace gibbsflock
