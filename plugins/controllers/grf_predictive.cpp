// grf_predictive: the paper's heuristic predictive flocking controller
// (Algorithm 1 with eq:rectify control space), composed of a candidate
// sampler and potential-energy plugins.
//
// Per step, for robot i with clique C = obs.clique (C[0] = i):
//  1. for every member h: u_g,h = sum of the energies' heuristic terms, with
//     h's neighbours = the other clique members within r_s of h (robot i knows
//     only its clique) and the reference x_r(t); its candidates U_h from the
//     sampler (or, with neighbor_model current_input, h != i holds u_prev);
//     the predicted states at t + H with the candidate held for H, exactly one
//     plant step of length H (velocity scaled to v_max, position moved with
//     the acceleration actually applied, as the simulator does);
//  2. unary energies phi_h[m] (obstacles perceived at t, dynamic ones moved by
//     H v; reference x_r(t + H)), and one pairwise matrix per pair of members
//     within r_s of each other, from the energies that are pairwise;
//  3. mean-field coordinate ascent (gibbsflock/mean_field.hpp);
//  4. u* = U_i[argmax q_i], lowest index on ties.
// Optional hard safety filter on robot i's candidates (algorithm.md, "Known
// weakness"; docs/deviations.md, "Safety in crowded crossings"). Every buffer lives in the controller's workspace, grown only when
// a step needs more than any step before.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "gibbsflock/controller.hpp"
#include "gibbsflock/energy.hpp"
#include "gibbsflock/mean_field.hpp"
#include "gibbsflock/reference.hpp"
#include "gibbsflock/sampler.hpp"

namespace gibbsflock {
namespace {

template <class T>
void grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}
void grow(Eigen::Matrix3Xd& m, Eigen::Index cols) {
  if (m.cols() < cols) m.resize(3, cols);
}

}  // namespace

class GrfPredictive final : public Controller {
 public:
  static std::vector<ParamSpec> parameters() {
    const double inf = std::numeric_limits<double>::infinity();
    return {
        ParamSpec::positive("horizon", 0.15, "s",
                            "prediction horizon H: a candidate is held for H, energies are evaluated at t + H"),
        ParamSpec::section(
            "inference",
            {
                ParamSpec::positive("tolerance", 1e-6, "", "stop when a sweep changes no q by this much or more"),
                ParamSpec::integer("max_iterations", 50, 1, 100000, "most mean-field sweeps per step").not_tunable(),
            },
            "mean-field inference (Algorithm 1)"),
        ParamSpec::plugin("sampler", "sampler", "candidate controls of every clique member"),
        ParamSpec::plugin_list("energies", "energy", "potential-energy terms (unary and pairwise)"),
        ParamSpec::choice("neighbor_model", "full_set", {"full_set", "current_input"},
                          "full_set: every member gets its own candidate set from its own u_g; current_input: "
                          "neighbours hold their last input (point masses), q_i is one softmax"),
        ParamSpec::section(
            "safety_filter",
            {
                ParamSpec::boolean("enabled", false, "drop own candidates whose held-input path comes too close"),
                ParamSpec::positive("horizon", 0.5, "s", "how long the candidate is held for the check"),
                ParamSpec::real("margin", 0.03, "m", 0.0, inf, "extra distance beyond the safety distance"),
                ParamSpec::choice("fallback", "best_sampled", {"best_sampled", "braking", "uniform"},
                                  "when no sampled candidate passes: best_sampled keeps the sampled candidate of "
                                  "largest clearance (algorithm.md); braking also tries full braking -u_max v/|v|; "
                                  "uniform filters the sampler's set for u_g = 0 instead (heuristic_cone, uniform: "
                                  "the full grid). If still none passes, the one of largest clearance is kept"),
            },
            "hard safety filter (algorithm.md, Known weakness); off in the paper"),
    };
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    horizon_ = p.get_double("horizon");
    if (horizon_ < ctx.scene().dt)
    {
      std::ostringstream msg;
      msg << "the prediction horizon (" << horizon_ << " s) is shorter than time.dt (" << ctx.scene().dt
          << " s): a candidate is held for a whole step, so H >= dt";
      p.fail("horizon", msg.str());
    }
    const Params& inference = p.get_section("inference");
    options_.tolerance = inference.get_double("tolerance");
    options_.max_iterations = static_cast<int>(inference.get_int("max_iterations"));
    sampler_ = ctx.create<Sampler>(p.get_plugin("sampler"));
    energies_.clear();
    pairwise_.clear();
    for (const PluginEntry& e : p.get_plugins("energies")) {
      energies_.push_back(ctx.create<Energy>(e));
      if (energies_.back()->is_pairwise()) pairwise_.push_back(energies_.back().get());
    }
    current_input_ = p.get_string("neighbor_model") == "current_input";
    const Params& sf = p.get_section("safety_filter");
    filter_enabled_ = sf.get_bool("enabled");
    filter_horizon_ = sf.get_double("horizon");
    if (filter_enabled_ && filter_horizon_ < ctx.scene().dt - 1e-12) {
      std::ostringstream msg;
      msg << "the safety filter's horizon (" << filter_horizon_ << " s) is shorter than time.dt (" << ctx.scene().dt
          << " s); it checks whole steps, so use at least dt";
      sf.fail("horizon", msg.str());
    }
    filter_margin_ = sf.get_double("margin");
    const std::string fallback = sf.get_string("fallback");
    fallback_ = fallback == "uniform"   ? Fallback::kUniform
                : fallback == "braking" ? Fallback::kBraking
                                        : Fallback::kBestSampled;
    // One spare column per member block for the braking candidate.
    capacity_ = std::max(1, sampler_->capacity()) + (filter_enabled_ ? 1 : 0);
  }

  // A fault inside a nested plugin is reported with that plugin's name (the
  // host adds this controller, the robot and the step).
  Vec3 compute(const Observation& obs, ControlReport& report) override {
    current_ = nullptr;
    try {
      return compute_inner(obs, report);
    } catch (const std::exception& e) {
      if (current_ == nullptr) throw;
      const bool is_sampler = current_ == static_cast<const Plugin*>(sampler_.get());
      throw std::runtime_error(std::string(is_sampler ? "sampler" : "energy") + " '" + current_->instance_name() +
                               "' (type " + current_->type_name() + ") failed: " + e.what());
    }
  }

 private:
  Vec3 compute_inner(const Observation& obs, ControlReport& report) {
    const int c = static_cast<int>(obs.clique.size());
    report = ControlReport{};
    if (c == 0) return Vec3::Zero();
    if (obs.reference == nullptr) throw std::invalid_argument("grf_predictive: the observation has no reference");
    const Limits& lim = obs.limits;
    const double h_pred = horizon_;
    const ReferenceSample ref_now = obs.reference->sample(obs.t);
    const ReferenceSample ref_pred = obs.reference->sample(obs.t + h_pred);
    Workspace& w = ws_;
    w.prepare(obs, capacity_);

    // Who perceives whom: members within r_s of each other (at t).
    const double rs = lim.sensing_radius;
    for (int a = 0; a < c; ++a) {
      w.near[static_cast<size_t>(a * c + a)] = 0;
      for (int b = a + 1; b < c; ++b) {
        const bool n = (obs.clique[static_cast<size_t>(a)].state.p - obs.clique[static_cast<size_t>(b)].state.p).norm() <= rs;
        w.near[static_cast<size_t>(a * c + b)] = w.near[static_cast<size_t>(b * c + a)] = n ? 1 : 0;
      }
    }

    // 1. Heuristic, candidates and predicted states of every member.
    int offset = 0;
    for (int h = 0; h < c; ++h) {
      const size_t uh = static_cast<size_t>(h);
      const Agent& a = obs.clique[uh];
      int nn = 0;
      for (int j = 0; j < c; ++j)
        if (w.near[uh * static_cast<size_t>(c) + static_cast<size_t>(j)]) w.neighbours[static_cast<size_t>(nn++)] = obs.clique[static_cast<size_t>(j)].state;
      const HeuristicInput hin{a, std::span<const RobotState>(w.neighbours.data(), static_cast<size_t>(nn)), ref_now, lim};
      HeuristicSum sum;
      for (const auto& e : energies_) {
        current_ = e.get();
        e->add_heuristic(hin, sum);
      }
      current_ = sampler_.get();
      w.u_g[uh] = sum.total;
      w.u_avoid[uh] = sum.avoidance;

      int n = 0;
      if (h == 0 || !current_input_) {
        // A guard column right after the block catches a sampler that writes
        // past its capacity (the buffer has one spare column for it).
        w.u.col(offset + capacity_).setConstant(kGuard);
        n = sampler_->sample(sum.total, lim.u_max, w.u.middleCols(offset, capacity_));
        if (!(w.u.col(offset + capacity_).array() == kGuard).all())
          throw std::logic_error("grf_predictive: sampler '" + sampler_->type_name() +
                                 "' wrote past its candidate buffer (capacity " + std::to_string(capacity_) +
                                 " columns)");
        if (n < 1 || n > capacity_)
          throw std::logic_error("grf_predictive: sampler '" + sampler_->type_name() + "' wrote " + std::to_string(n) +
                                 " candidates (capacity " + std::to_string(capacity_) + ")");
      } else {
        w.u.col(offset) = a.u_prev;
        n = 1;
      }
      if (h == 0 && filter_enabled_) n = safety_filter(obs, offset, n);
      for (int m = 0; m < n; ++m) {
        const Vec3 u = w.u.col(offset + m);
        Vec3 v = a.state.v + h_pred * u;
        const double vn = v.norm();
        if (vn > lim.v_max) v *= lim.v_max / vn;
        // One plant step of length H: the position moves with the applied
        // acceleration (v_H - v)/H; without saturation p + H v + H^2/2 u.
        w.v.col(offset + m) = v;
        w.p.col(offset + m) = a.state.p + 0.5 * h_pred * (a.state.v + v);
      }
      w.offset[uh] = offset;
      w.count[uh] = n;
      offset += n;
    }
    const int total = offset;

    // 2. Unary vectors and pairwise matrices.
    w.mf.reset(std::span<const int>(w.count.data(), static_cast<size_t>(c)));
    int64_t evaluations = 0;
    size_t obst = 0;
    for (int h = 0; h < c; ++h) {
      const size_t uh = static_cast<size_t>(h);
      const Agent& a = obs.clique[uh];
      const size_t first = obst;
      for (const BetaPoint& b : a.obstacles) {
        BetaPoint moved = b;
        if (b.dynamic) moved.p = b.p + h_pred * b.v;
        w.obstacles[obst++] = moved;
      }
      const UnaryInput uin{a, std::span<const BetaPoint>(w.obstacles.data() + first, obst - first), ref_pred, h_pred,
                           w.u_g[uh], w.u_avoid[uh], lim};
      auto phi = w.mf.unary(h);
      const auto p = w.p.middleCols(w.offset[uh], w.count[uh]);
      const auto v = w.v.middleCols(w.offset[uh], w.count[uh]);
      for (const auto& e : energies_) {
        current_ = e.get();
        e->add_unary(uin, p, v, phi);
        if (!phi.allFinite()) throw std::runtime_error("returned a non-finite unary energy");
      }
      evaluations += w.count[uh];
    }
    if (!pairwise_.empty()) {
      for (int a = 0; a < c; ++a)
        for (int b = a + 1; b < c; ++b) {
          if (!w.near[static_cast<size_t>(a * c + b)]) continue;
          const size_t ua = static_cast<size_t>(a), ub = static_cast<size_t>(b);
          const int k = w.mf.couple(a, b);
          auto psi = w.mf.pairwise(k);
          const auto pa = w.p.middleCols(w.offset[ua], w.count[ua]);
          const auto va = w.v.middleCols(w.offset[ua], w.count[ua]);
          const auto pb = w.p.middleCols(w.offset[ub], w.count[ub]);
          const auto vb = w.v.middleCols(w.offset[ub], w.count[ub]);
          for (const Energy* e : pairwise_) {
            current_ = e;
            e->add_pairwise(pa, va, pb, vb, psi);
          }
          if (!psi.allFinite()) throw std::runtime_error("returned a non-finite pairwise energy");
          evaluations += static_cast<int64_t>(w.count[ua]) * w.count[ub];
        }
    }

    // 3-4. Mean field, then the most probable own candidate.
    current_ = nullptr;
    const MeanFieldResult r = w.mf.solve(options_);
    const int best = w.mf.argmax(0);
    report.candidates = total;
    report.iterations = r.sweeps;
    report.energy_evaluations = evaluations;
    return w.u.col(w.offset[0] + best);
  }

 private:
  struct Workspace {
    Eigen::Matrix3Xd u, p, v;  // candidates and predicted states, members' blocks side by side
    std::vector<int> offset, count;
    std::vector<Vec3> u_g, u_avoid;
    std::vector<RobotState> neighbours;
    std::vector<BetaPoint> obstacles;
    std::vector<char> near;  // c x c
    std::vector<double> clearance;
    MeanField mf;

    void prepare(const Observation& obs, int capacity) {
      const size_t c = obs.clique.size();
      grow(u, static_cast<Eigen::Index>(c) * capacity + 1);  // + the guard column
      grow(p, static_cast<Eigen::Index>(c) * capacity);
      grow(v, static_cast<Eigen::Index>(c) * capacity);
      grow(offset, c);
      grow(count, c);
      grow(u_g, c);
      grow(u_avoid, c);
      grow(neighbours, c);
      grow(near, c * c);
      grow(clearance, static_cast<size_t>(capacity));
      size_t n_obst = 0;
      for (const Agent& a : obs.clique) n_obst += a.obstacles.size();
      grow(obstacles, n_obst);
    }
  };

  // Drops robot i's candidates (columns [off, off + n) of the workspace) whose
  // held-input path over the filter horizon, integrated like the plant with
  // the observation's dt, comes within the safety distance + margin of a
  // constant-velocity prediction of a clique neighbour (2 r_c), a static
  // beta-point (r_c) or a dynamic obstacle (r_c + r_beta). Survivors keep
  // their order. If none survives: fallback uniform replaces the set by the
  // sampler's set for u_g = 0 (the full grid) and filters that; braking adds
  // -u_max v/|v| (when |v| > 0) and filters it; best_sampled does neither.
  // If still none survives, the one of largest clearance (lowest index on
  // ties) among the last set examined is kept alone. Returns the new count.
  int safety_filter(const Observation& obs, int off, int n) {
    Workspace& w = ws_;
    for (int m = 0; m < n; ++m) w.clearance[static_cast<size_t>(m)] = clearance(obs, w.u.col(off + m));
    int kept = keep_passing(off, n);
    if (kept == 0 && fallback_ == Fallback::kUniform) {
      w.u.col(off + capacity_ - 1).setConstant(kGuard);
      n = sampler_->sample(Vec3::Zero(), obs.limits.u_max, w.u.middleCols(off, capacity_ - 1));
      if (!(w.u.col(off + capacity_ - 1).array() == kGuard).all())
        throw std::logic_error("grf_predictive: sampler '" + sampler_->type_name() +
                               "' wrote past its candidate buffer (capacity " + std::to_string(capacity_ - 1) +
                               " columns)");
      for (int m = 0; m < n; ++m) w.clearance[static_cast<size_t>(m)] = clearance(obs, w.u.col(off + m));
      kept = keep_passing(off, n);
    } else if (kept == 0 && fallback_ == Fallback::kBraking) {
      const Vec3& v = obs.clique[0].state.v;
      const double s = v.norm();
      if (s > 1e-9) {
        w.u.col(off + n) = (-obs.limits.u_max / s) * v;
        w.clearance[static_cast<size_t>(n)] = clearance(obs, w.u.col(off + n));
        kept = keep_passing(off, ++n);
      }
    }
    if (kept > 0) return kept;
    int best = 0;
    for (int m = 1; m < n; ++m)
      if (w.clearance[static_cast<size_t>(m)] > w.clearance[static_cast<size_t>(best)]) best = m;
    w.u.col(off) = w.u.col(off + best);
    return 1;
  }

  // Moves the candidates [off, off + n) whose clearance passes the margin to
  // the front, in order, and returns how many; none passing leaves all as is.
  int keep_passing(int off, int n) {
    Workspace& w = ws_;
    int kept = 0;
    for (int m = 0; m < n; ++m)
      if (w.clearance[static_cast<size_t>(m)] >= filter_margin_) w.u.col(off + kept++) = w.u.col(off + m);
    return kept;
  }

  // The least distance beyond the safety distance along robot i's path with u
  // held for the filter horizon (integrated like the plant with the
  // observation's dt), against constant-velocity predictions of the clique
  // neighbours (2 r_c) and dynamic obstacles (r_c + r_beta) and the static
  // beta-points (r_c).
  double clearance(const Observation& obs, const Vec3& u) const {
    const Agent& self = obs.clique[0];
    const Limits& lim = obs.limits;
    const double dt = obs.dt > 0.0 ? obs.dt : 0.05;
    const int steps = std::max(1, static_cast<int>(std::ceil(filter_horizon_ / dt - 1e-9)));
    Vec3 p = self.state.p, v = self.state.v;
    double c = std::numeric_limits<double>::infinity();
    for (int k = 1; k <= steps; ++k) {
      Vec3 vn = v + dt * u;
      const double s = vn.norm();
      if (s > lim.v_max) vn *= lim.v_max / s;
      p += 0.5 * dt * (v + vn);
      v = vn;
      const double tau = k * dt;
      for (size_t j = 1; j < obs.clique.size(); ++j) {
        const RobotState& o = obs.clique[j].state;
        c = std::min(c, (p - (o.p + tau * o.v)).norm() - 2.0 * lim.radius);
      }
      for (const BetaPoint& b : self.obstacles) {
        const Vec3 q = b.dynamic ? Vec3(b.p + tau * b.v) : b.p;
        const double safe = b.dynamic ? lim.radius + b.radius : lim.radius;
        c = std::min(c, (p - q).norm() - safe);
      }
    }
    return c;
  }

  double horizon_ = 0.15;
  MeanFieldOptions options_;
  Owned<Sampler> sampler_;
  std::vector<Owned<Energy>> energies_;
  std::vector<const Energy*> pairwise_;
  bool current_input_ = false;
  bool filter_enabled_ = false;
  enum class Fallback { kBestSampled, kBraking, kUniform };
  Fallback fallback_ = Fallback::kBestSampled;
  double filter_horizon_ = 0.5;
  double filter_margin_ = 0.03;
  int capacity_ = 1;
  const Plugin* current_ = nullptr;  // the nested plugin being called, for fault messages
  static constexpr double kGuard = 1.2345678901234567e300;  // no control is ever this large
  Workspace ws_;
};

}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::GrfPredictive, "grf_predictive",
                  "the paper's heuristic predictive controller: GRF energies, candidate sampler, mean-field inference")
