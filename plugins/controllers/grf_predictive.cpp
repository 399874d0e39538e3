// grf_predictive: the paper's heuristic predictive flocking controller
// (Algorithm 1 with the candidate set of eq. (19)), composed of a candidate
// sampler and potential-energy plugins.
//
// Per step, for robot i with clique C = obs.clique (C[0] = i), members taken
// in ascending robot id wherever an order matters:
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
// Optional hard safety filter on robot i's candidates (docs/algorithm.md, "Known
// weakness and the safety filter"; docs/deviations.md, "Safety in crowded crossings").
// Member blocks and pair matrices go through a CliqueCache: the group's one
// (share_cliques, exact perception) so that each is computed once per step for
// the whole group, or a private one. The private cache and the workspace are
// scratch leased per call from the group's ScratchPool (one per thread), sized
// at configure time for cliques of up to min(group, 65) members and the most
// obstacles a robot can perceive; a larger clique grows them, at least
// doubling.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/clique_cache.hpp"
#include "gibbsflock/controller.hpp"
#include "gibbsflock/energy.hpp"
#include "gibbsflock/mean_field.hpp"
#include "gibbsflock/reference.hpp"
#include "gibbsflock/sampler.hpp"
#include "gibbsflock/scratch_pool.hpp"

namespace gibbsflock {
namespace {

// Grows to at least n, doubling: a run's cliques grow a little at a time, and
// each new maximum would otherwise allocate.
template <class T>
void grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(std::max(n, 2 * v.size()));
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
                ParamSpec::real("memory_mib", 1024, "MiB", 0.0, 1 << 20,
                                "most memory one call may take for its pair matrices (candidates x candidates "
                                "doubles per pair of clique members within r_s) and candidate buffers; per "
                                "concurrent call, and each thread's scratch keeps the largest it has needed. A "
                                "configuration whose largest possible pair (with the scratch sized at configure) "
                                "exceeds it is an error, and so is a clique needing more at run time")
                    .open_lower()
                    .not_tunable(),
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
                                  "largest clearance (docs/algorithm.md); braking also tries full braking -u_max v/|v|; "
                                  "uniform filters the sampler's set for u_g = 0 instead (heuristic_cone, uniform: "
                                  "the full grid). If still none passes, the one of largest clearance is kept"),
            },
            "hard safety filter (docs/algorithm.md, Known weakness); off in the paper"),
        ParamSpec::boolean("share_cliques", true,
                           "with exact perception, compute each member block (candidates, predicted states, unary "
                           "energies) and each pair matrix once per step for the whole group and reuse it in every "
                           "clique holding it; the controls are identical either way. A step shares only while the "
                           "last sharing step reused at least 10 % of its work (else 19 steps compute alone, then "
                           "it measures again)")
            .not_tunable(),
    };
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    horizon_ = p.get_double("horizon");
    plant_ = ctx.scene().plant;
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
    memory_mib_ = inference.get_double("memory_mib");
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
    // Checked before anything is sized by the capacity: a grid of 360 x 360
    // directions and 100 magnitudes would otherwise reserve gigabytes here
    // and ask for petabytes at the first pair. The largest pair that can
    // occur: none without pairwise energies or in a group of one; robot i's
    // candidates against a neighbour's held input with current_input.
    const int c_call = std::clamp(ctx.scene().group_count, 1, kReservedClique);
    const bool pairs_possible = !pairwise_.empty() && ctx.scene().group_count != 1;
    const int64_t pair_entries = !pairs_possible ? 0 : int64_t{capacity_} * (current_input_ ? 1 : capacity_);
    {
      const double pair = mib(pair_entries);
      const double scratch = mib(int64_t{capacity_} * candidate_doubles(c_call + 1));
      if (pair + scratch > memory_mib_) {
        std::ostringstream msg;
        msg << "the sampler offers up to " << capacity_ << " candidates per robot"
            << (filter_enabled_ ? " (one more with the safety filter)" : "") << ": ";
        if (pairs_possible)
          msg << "one pair matrix of " << capacity_ << " x " << (current_input_ ? 1 : capacity_) << " doubles takes "
              << pair << " MiB and ";
        msg << "the candidate buffers for cliques of up to " << c_call << " member(s) take " << scratch
            << " MiB, more than inference.memory_mib (" << memory_mib_
            << " MiB); use fewer candidates (k_theta, k_phi, n_u) or raise inference.memory_mib";
        p.fail("sampler", msg.str());
      }
    }
    // Scratch (workspace, mean field, private cache) is leased per call from
    // the group's pool, one per thread, so it can be sized here for any clique
    // up to kReservedClique members (or the whole group) and the most
    // obstacles a robot can perceive: no step allocates, and memory is
    // threads x one clique.
    const int capacity = capacity_, obstacles = std::max(0, ctx.scene().max_obstacle_points);
    const size_t cap = static_cast<size_t>(capacity_);
    auto blocks = [&](size_t c) {  // one call's: every member and robot i's filtered one, every pair, their keys
      return std::array<size_t, 3>{c + 1, pairs_possible ? c * (c - 1) / 2 : 0, (c + 1) * (c - 1)};
    };
    const auto call = blocks(static_cast<size_t>(c_call));
    scratch_ = std::static_pointer_cast<ScratchPool<Scratch>>(
        ctx.group_shared("grf_predictive/scratch", [] { return std::make_shared<ScratchPool<Scratch>>(); }));
    scratch_->reserve(ctx.scene().threads, [=](Scratch& s) {
      s.ws.reserve(c_call, capacity, obstacles);
      s.cache.reserve(call[0], call[1], cap, call[2], static_cast<size_t>(pair_entries));
    });
    // The shared cache holds a whole step of the group: sized for cliques of
    // min(group, 13) members on average, and limited (CliqueCache::limit).
    shared_.reset();
    if (p.get_bool("share_cliques")) {
      shared_ = std::static_pointer_cast<CliqueCache>(
          ctx.group_shared("grf_predictive/clique_cache", [] { return std::make_shared<CliqueCache>(); }));
      const size_t g = static_cast<size_t>(std::max(1, ctx.scene().group_count));
      const auto step = blocks(static_cast<size_t>(std::clamp(ctx.scene().group_count, 1, 13)));
      shared_->reserve(g * step[0], g * step[1], cap, g * step[2], static_cast<size_t>(pair_entries));
      shared_->limit();
    }
  }

  // A fault inside a nested plugin is reported with that plugin's name (the
  // host adds this controller, the robot and the step).
  Vec3 compute(const Observation& obs, ControlReport& report) override {
    current_ = nullptr;
    try {
      ScratchPool<Scratch>::Scoped scratch(*scratch_);  // returned however the call ends
      ws_ = &(*scratch).ws;
      if (shared_ != nullptr && obs.snapshot != 0 && distinct_ids(obs) && shared_->shares(obs.snapshot)) {
        try {
          Vec3 u;
          if (compute_inner(obs, report, *shared_, obs.snapshot, true, u)) return u;
          // Refused: the step's shared work reached its limit. Compute alone.
        } catch (const SharedWorkFailed&) {
          // Another robot's computation of a block we need failed: redo ours
          // alone, which meets (and names) the same fault if it is real.
        }
      }
      Vec3 u;
      compute_inner(obs, report, (*scratch).cache, scratch.serial(), false, u);  // a private cache never refuses
      return u;
    } catch (const std::exception& e) {
      if (current_ == nullptr) throw;
      const bool is_sampler = current_ == static_cast<const Plugin*>(sampler_.get());
      throw std::runtime_error(std::string(is_sampler ? "sampler" : "energy") + " '" + current_->instance_name() +
                               "' (type " + current_->type_name() + ") failed: " + e.what());
    }
  }

 private:
  static double mib(int64_t doubles) { return static_cast<double>(doubles) * sizeof(double) / (1024.0 * 1024.0); }
  // Doubles per candidate in the buffers of a clique of c member blocks
  // (padding aside): per block, its controls, positions, velocities (9) and
  // unary energies (1), and the mean field's unary and belief (2); once, the
  // workspace's candidate matrices (su, sp, sv, fu: 12), unary and clearance
  // (2), and the mean field's field, product and update (3).
  static constexpr int64_t kMemberDoubles = 12, kCallDoubles = 17;
  // pairs: within r_s, or -1 without pairwise energies, -2 while the member
  // blocks are still being made.
  [[noreturn]] void over_memory(int c, int64_t pairs, double need) const {
    std::ostringstream msg;
    msg << "the clique of " << c << " members";
    if (pairs >= 0) msg << " (" << pairs << " pairs within r_s)";
    msg << " needs " << (pairs == -2 ? "at least " : "") << need << " MiB for its "
        << (pairs >= 0 ? "pair matrices and candidate buffers" : "candidate buffers") << ", more than inference.memory_mib ("
        << memory_mib_ << " MiB); use fewer candidates or raise inference.memory_mib";
    throw std::runtime_error(msg.str());
  }
  static int64_t candidate_doubles(int64_t c) { return kMemberDoubles * c + kCallDoubles; }

  // Member block variants (part of the cache key).
  enum Variant : int32_t { kSampled = 0, kHeldInput = 1, kFiltered = 2 };

  static bool distinct_ids(const Observation& obs) {
    for (size_t a = 0; a < obs.clique.size(); ++a) {
      if (obs.clique[a].id < 0) return false;
      for (size_t b = 0; b < a; ++b)
        if (obs.clique[a].id == obs.clique[b].id) return false;
    }
    return true;
  }

  // Steps 1-4 with the member and pair blocks taken from `cache`: the group's
  // (shared) or a private one (leased empty for this call). Both run the
  // same code on the same data, so the result is identical.
  // Returns false (u unset) if the shared cache refused a claim.
  bool compute_inner(const Observation& obs, ControlReport& report, CliqueCache& cache, uint64_t snapshot,
                     bool shared, Vec3& u) {
    const int c = static_cast<int>(obs.clique.size());
    current_ = nullptr;  // a refused shared attempt may have stopped inside a plugin's turn
    report = ControlReport{};
    if (c == 0) {
      u = Vec3::Zero();
      return true;
    }
    if (obs.reference == nullptr) throw std::invalid_argument("grf_predictive: the observation has no reference");
    const Limits& lim = obs.limits;
    Workspace& w = *ws_;
    w.prepare(obs, capacity_);
    const ReferenceSample ref_now = obs.reference->sample(obs.t);
    const ReferenceSample ref_pred = obs.reference->sample(obs.t + horizon_);
    // Cache keys: robot ids when shared; clique indices when private (a
    // hand-made clique may leave ids unset).
    auto key = [&](int h) { return shared ? obs.clique[static_cast<size_t>(h)].id : static_cast<int32_t>(h); };

    // Who perceives whom: members within r_s of each other (at t); members in
    // ascending id, so that sums over neighbours do not depend on whose
    // clique they are computed in.
    const double rs = lim.sensing_radius;
    for (int a = 0; a < c; ++a) {
      w.near[static_cast<size_t>(a * c + a)] = 0;
      for (int b = a + 1; b < c; ++b) {
        const bool n = (obs.clique[static_cast<size_t>(a)].state.p - obs.clique[static_cast<size_t>(b)].state.p).norm() <= rs;
        w.near[static_cast<size_t>(a * c + b)] = w.near[static_cast<size_t>(b * c + a)] = n ? 1 : 0;
      }
    }
    auto before = [&](int a, int b) {  // ascending id (clique index on ties); also a pair matrix's orientation
      const int32_t ia = obs.clique[static_cast<size_t>(a)].id, ib = obs.clique[static_cast<size_t>(b)].id;
      return ia != ib ? ia < ib : a < b;
    };
    for (int a = 0; a < c; ++a) w.order[static_cast<size_t>(a)] = a;
    std::sort(w.order.begin(), w.order.begin() + c, before);

    // 1-2a. Member blocks: heuristic, candidates, predicted states, unary energies.
    // Their memory is checked as they come (a dense clique of large blocks
    // is stopped after one block too many, not after all of them).
    int64_t evaluations = 0, reused = 0, total = 0, so_far = 0;
    auto check_members = [&](int count) {
      so_far += count;
      const double need = mib(kMemberDoubles * so_far + kCallDoubles * int64_t{capacity_});
      if (need > memory_mib_) over_memory(c, -2, need);
    };
    for (int h = 0; h < c; ++h) {
      const size_t uh = static_cast<size_t>(h);
      int nn = 0;
      for (int k = 0; k < c; ++k) {
        const int j = w.order[static_cast<size_t>(k)];
        if (!w.near[uh * static_cast<size_t>(c) + static_cast<size_t>(j)]) continue;
        w.neighbour_keys[static_cast<size_t>(nn)] = key(j);
        w.neighbours[static_cast<size_t>(nn++)] = obs.clique[static_cast<size_t>(j)].state;
      }
      const std::span<const int32_t> keys(w.neighbour_keys.data(), static_cast<size_t>(nn));
      const Variant variant = (h != 0 && current_input_) ? kHeldInput : kSampled;
      auto claim = cache.claim_member(snapshot, key(h), variant, keys);
      if (claim.refused) return false;
      if (claim.compute) {
        try {
          compute_member(obs, h, nn, variant, 0, ref_now, ref_pred, Vec3::Zero(), Vec3::Zero(), *claim.block, cache);
        } catch (...) {
          cache.abandon(*claim.block);
          throw;
        }
      } else {
        reused += claim.block->count;
      }
      w.blocks[uh] = claim.block;
      check_members(claim.block->count);
    }
    // The safety filter acts on robot i's own candidates. When it keeps all of
    // them the sampled block stands; otherwise robot i gets a block of its own.
    if (filter_enabled_) {
      const MemberBlock& self = *w.blocks[0];
      w.fu.leftCols(self.count) = self.controls();
      const int n = safety_filter(obs, self.count);
      if (n != self.count || w.fu.leftCols(n) != self.controls()) {
        int nn = 0;
        for (int k = 0; k < c; ++k)
          if (w.near[static_cast<size_t>(w.order[static_cast<size_t>(k)])])
            w.neighbour_keys[static_cast<size_t>(nn++)] = key(w.order[static_cast<size_t>(k)]);
        auto claim = cache.claim_member(snapshot, key(0), kFiltered,
                                        std::span<const int32_t>(w.neighbour_keys.data(), static_cast<size_t>(nn)));
        if (claim.refused) return false;
        if (claim.compute) {
          try {
            compute_member(obs, 0, 0, kFiltered, n, ref_now, ref_pred, self.u_g, self.u_avoid, *claim.block, cache);
          } catch (...) {
            cache.abandon(*claim.block);
            throw;
          }
        } else {
          reused += claim.block->count;
        }
        w.blocks[0] = claim.block;
      }
    }
    for (int h = 0; h < c; ++h) {
      w.count[static_cast<size_t>(h)] = w.blocks[static_cast<size_t>(h)]->count;
      total += w.count[static_cast<size_t>(h)];
    }
    evaluations += total;
    // The memory of this call's pair matrices and candidate buffers, checked
    // before the mean field is sized or any pair is claimed, and on the
    // shared and private paths alike (so the outcome does not depend on
    // sharing or threads).
    {
      int64_t doubles = kMemberDoubles * total + kCallDoubles * int64_t{capacity_}, pairs = 0;
      if (!pairwise_.empty())
        for (int a = 0; a < c; ++a)
          for (int b = a + 1; b < c; ++b)
            if (w.near[static_cast<size_t>(a * c + b)]) {
              doubles += static_cast<int64_t>(w.count[static_cast<size_t>(a)]) * w.count[static_cast<size_t>(b)];
              ++pairs;
            }
      if (mib(doubles) > memory_mib_) over_memory(c, pairwise_.empty() ? -1 : pairs, mib(doubles));
    }

    w.mf.reset(std::span<const int>(w.count.data(), static_cast<size_t>(c)));
    for (int h = 0; h < c; ++h) w.mf.unary(h) = w.blocks[static_cast<size_t>(h)]->unary();

    // 2b. Pairwise matrices of the members within r_s of each other.
    if (!pairwise_.empty()) {
      for (int a = 0; a < c; ++a)
        for (int b = a + 1; b < c; ++b) {
          if (!w.near[static_cast<size_t>(a * c + b)]) continue;
          const int lo = before(a, b) ? a : b, hi = lo == a ? b : a;
          const MemberBlock& blo = *w.blocks[static_cast<size_t>(lo)];
          const MemberBlock& bhi = *w.blocks[static_cast<size_t>(hi)];
          auto claim = cache.claim_pair(snapshot, blo, bhi);
          if (claim.refused) return false;
          const int64_t entries = static_cast<int64_t>(blo.count) * bhi.count;
          if (claim.compute) {
            try {
              auto psi = claim.block->matrix();
              psi.setZero();
              for (const Energy* e : pairwise_) {
                current_ = e;
                e->add_pairwise(blo.positions(), blo.velocities(), bhi.positions(), bhi.velocities(), psi);
              }
              if (!psi.allFinite()) throw std::runtime_error("returned a non-finite pairwise energy");
            } catch (...) {
              cache.abandon(*claim.block);
              throw;
            }
            cache.publish(*claim.block);
          } else {
            reused += entries;
          }
          w.mf.couple_external(lo, hi, claim.block->psi);
          evaluations += entries;
        }
    }

    // 3-4. Mean field, then the most probable own candidate.
    current_ = nullptr;
    const MeanFieldResult r = w.mf.solve(options_);
    const int best = w.mf.argmax(0);
    report.candidates = total;
    report.iterations = r.sweeps;
    report.energy_evaluations = evaluations;
    report.reused_evaluations = reused;
    u = w.blocks[0]->controls().col(best);
    return true;
  }

  // Fills member h's block: its heuristic from its first `nn` neighbours in
  // w.neighbours (variants kSampled, kHeldInput) or the given one (kFiltered),
  // its candidates (sampled; its last input; or the first `given` columns of
  // w.fu), the predicted states at t + H with the candidate held for H,
  // exactly one plant step of length H (velocity scaled to v_max, position
  // moved with the acceleration actually applied, as the simulator does), and
  // the unary energies (obstacles perceived at t, dynamic ones moved by H v;
  // reference x_r(t + H)). Computed in the workspace's scratch, then published.
  void compute_member(const Observation& obs, int h, int nn, Variant variant, int given, const ReferenceSample& ref_now,
                      const ReferenceSample& ref_pred, Vec3 u_g, Vec3 u_avoid, MemberBlock& block, CliqueCache& cache) {
    Workspace& w = *ws_;
    const Agent& a = obs.clique[static_cast<size_t>(h)];
    const Limits& lim = obs.limits;
    const double h_pred = horizon_;
    if (variant != kFiltered) {
      const HeuristicInput hin{a, std::span<const RobotState>(w.neighbours.data(), static_cast<size_t>(nn)), ref_now, lim};
      HeuristicSum sum;
      for (const auto& e : energies_) {
        current_ = e.get();
        e->add_heuristic(hin, sum);
      }
      u_g = sum.total;
      u_avoid = sum.avoidance;
    }
    int n = 0;
    if (variant == kSampled) {
      // A guard column right after the block catches a sampler that writes
      // past its capacity (the buffer has one spare column for it).
      current_ = sampler_.get();
      w.su.col(capacity_).setConstant(kGuard);
      n = sampler_->sample(u_g, lim.u_max, w.su.leftCols(capacity_));
      if (!(w.su.col(capacity_).array() == kGuard).all())
        throw std::logic_error("grf_predictive: sampler '" + sampler_->type_name() +
                               "' wrote past its candidate buffer (capacity " + std::to_string(capacity_) + " columns)");
      if (n < 1 || n > capacity_)
        throw std::logic_error("grf_predictive: sampler '" + sampler_->type_name() + "' wrote " + std::to_string(n) +
                               " candidates (capacity " + std::to_string(capacity_) + ")");
    } else if (variant == kHeldInput) {
      w.su.col(0) = a.u_prev;
      n = 1;
    } else {
      n = given;
      w.su.leftCols(n) = w.fu.leftCols(n);
    }
    for (int m = 0; m < n; ++m) {
      const PlantStep st = plant_.step(a.state, w.su.col(m), h_pred);  // the host's own plant
      w.sv.col(m) = st.next.v;
      w.sp.col(m) = st.next.p;
    }
    size_t obst = 0;
    for (const BetaPoint& b : a.obstacles) {
      BetaPoint moved = b;
      if (b.dynamic) moved.p = b.p + h_pred * b.v;
      w.obstacles[obst++] = moved;
    }
    const UnaryInput uin{a, std::span<const BetaPoint>(w.obstacles.data(), obst), ref_pred, h_pred, u_g, u_avoid, lim};
    auto phi = w.sphi.head(n);
    phi.setZero();
    const auto p = w.sp.leftCols(n);
    const auto v = w.sv.leftCols(n);
    for (const auto& e : energies_) {
      current_ = e.get();
      e->add_unary(uin, p, v, phi);
      if (!phi.allFinite()) throw std::runtime_error("returned a non-finite unary energy");
    }
    current_ = nullptr;
    cache.publish(block, u_g, u_avoid, n, w.su.data(), w.sp.data(), w.sv.data(), w.sphi.data());
  }

  struct Workspace {
    Eigen::Matrix3Xd su, sp, sv;  // one member's candidates and predicted states (scratch; su has a guard column)
    Eigen::VectorXd sphi;         // its unary energies
    Eigen::Matrix3Xd fu;          // robot i's candidates through the safety filter
    std::vector<int> order, count;
    std::vector<int32_t> neighbour_keys;
    std::vector<const MemberBlock*> blocks;
    std::vector<RobotState> neighbours;
    std::vector<BetaPoint> obstacles;
    std::vector<char> near;  // c x c
    std::vector<double> clearance;
    std::vector<int> threat_robots, threat_obstacles;  // indices the safety filter checks
    MeanField mf;

    // Buffers sized by the clique: at configure time for the expected largest
    // clique, then every step for the actual one (only ever growing).
    void size_for_clique(size_t c, int capacity) {
      grow(order, c);
      grow(count, c);
      grow(neighbour_keys, c);
      grow(blocks, c);
      grow(neighbours, c);
      grow(near, c * c);
      grow(clearance, static_cast<size_t>(capacity) + 1);
      if (threat_robots.capacity() < c) threat_robots.reserve(std::max(c, 2 * threat_robots.capacity()));
    }

    void reserve(int members, int capacity, int obstacle_points) {
      size_for_candidates(capacity);
      size_for_clique(static_cast<size_t>(members), capacity);
      mf.reserve(members, capacity);
      grow(obstacles, static_cast<size_t>(obstacle_points));
      threat_obstacles.reserve(static_cast<size_t>(obstacle_points));
    }

    // One member's candidates (su and fu with a guard column).
    void size_for_candidates(int capacity) {
      grow(su, capacity + 1);
      grow(sp, capacity);
      grow(sv, capacity);
      if (sphi.size() < capacity) sphi.resize(capacity);
      grow(fu, capacity + 1);
    }

    void prepare(const Observation& obs, int capacity) {
      size_for_candidates(capacity);
      size_for_clique(obs.clique.size(), capacity);
      // One member's obstacles at a time (sized at configure for the most a
      // robot can perceive).
      size_t n_obst = 0;
      for (const Agent& a : obs.clique) n_obst = std::max(n_obst, a.obstacles.size());
      grow(obstacles, n_obst);
      if (threat_obstacles.capacity() < n_obst) threat_obstacles.reserve(std::max(n_obst, 2 * threat_obstacles.capacity()));
    }
  };

  // Drops robot i's candidates (the first n columns of w.fu) whose held-input
  // path over the filter horizon, integrated like the plant with the
  // observation's dt, comes within the safety distance + margin of a
  // constant-velocity prediction of a clique neighbour (2 r_c), a static
  // beta-point (r_c) or a dynamic obstacle (r_c + r_beta). Survivors keep
  // their order. If none survives: fallback uniform replaces the set by the
  // sampler's set for u_g = 0 (the full grid) and filters that; braking adds
  // -u_max v/|v| (when |v| > 0) and filters it; best_sampled does neither.
  // If still none survives, the one of largest clearance (lowest index on
  // ties) among the last set examined is kept alone. Returns the new count.
  int safety_filter(const Observation& obs, int n) {
    Workspace& w = *ws_;
    select_threats(obs);
    for (int m = 0; m < n; ++m) w.clearance[static_cast<size_t>(m)] = clearance(obs, w.fu.col(m));
    int kept = keep_passing(n);
    if (kept == 0 && fallback_ == Fallback::kUniform) {
      current_ = sampler_.get();
      w.fu.col(capacity_ - 1).setConstant(kGuard);
      n = sampler_->sample(Vec3::Zero(), obs.limits.u_max, w.fu.leftCols(capacity_ - 1));
      if (!(w.fu.col(capacity_ - 1).array() == kGuard).all())
        throw std::logic_error("grf_predictive: sampler '" + sampler_->type_name() +
                               "' wrote past its candidate buffer (capacity " + std::to_string(capacity_ - 1) +
                               " columns)");
      if (n < 1 || n > capacity_ - 1)
        throw std::logic_error("grf_predictive: sampler '" + sampler_->type_name() + "' wrote " + std::to_string(n) +
                               " candidates (capacity " + std::to_string(capacity_ - 1) + ")");
      current_ = nullptr;
      for (int m = 0; m < n; ++m) w.clearance[static_cast<size_t>(m)] = clearance(obs, w.fu.col(m));
      kept = keep_passing(n);
    } else if (kept == 0 && fallback_ == Fallback::kBraking) {
      const Vec3& v = obs.clique[0].state.v;
      const double s = v.norm();
      if (s > 1e-9) {
        w.fu.col(n) = (-obs.limits.u_max / s) * v;
        w.clearance[static_cast<size_t>(n)] = clearance(obs, w.fu.col(n));
        kept = keep_passing(++n);
      }
    }
    if (kept > 0) return kept;
    int best = 0;
    for (int m = 1; m < n; ++m)
      if (w.clearance[static_cast<size_t>(m)] > w.clearance[static_cast<size_t>(best)]) best = m;
    w.fu.col(0) = w.fu.col(best);
    return 1;
  }

  // Moves the candidates among the first n columns of w.fu whose clearance
  // passes the margin to the front, in order, and returns how many; none
  // passing leaves all as is.
  int keep_passing(int n) {
    Workspace& w = *ws_;
    int kept = 0;
    for (int m = 0; m < n; ++m)
      if (w.clearance[static_cast<size_t>(m)] >= filter_margin_) w.fu.col(kept++) = w.fu.col(m);
    return kept;
  }

  // The least distance beyond the safety distance along robot i's path with u
  // held for the filter horizon (integrated like the plant with the
  // observation's dt), against constant-velocity predictions of the clique
  // neighbours (2 r_c) and dynamic obstacles (r_c + r_beta) and the static
  // beta-points (r_c).
  int filter_steps(const Observation& obs) const {
    const double dt = obs.dt > 0.0 ? obs.dt : 0.05;
    return std::max(1, static_cast<int>(std::ceil(filter_horizon_ / dt - 1e-9)));
  }

  // The neighbours and obstacles that could bring some candidate's path
  // within the margin. Robot i moves at most T max(v_max, |v|) in the filter
  // horizon T, a neighbour or moving obstacle T |v_o|; whatever starts farther
  // apart than that plus the safety distance and the margin (and 1e-9 m for
  // rounding) passes every candidate, so leaving it out changes no decision:
  // a passing candidate still passes, and a failing one's clearance (what the
  // fallback ranks) is a minimum over threats only. It saves most of the work.
  void select_threats(const Observation& obs) {
    Workspace& w = *ws_;
    const Agent& self = obs.clique[0];
    const Limits& lim = obs.limits;
    const double dt = obs.dt > 0.0 ? obs.dt : 0.05;
    const double reach = filter_steps(obs) * dt;
    const double own = reach * std::max(lim.v_max, self.state.v.norm()) * (1.0 + 1e-12);
    const double slack = filter_margin_ + 1e-9;
    w.threat_robots.clear();
    w.threat_obstacles.clear();
    for (size_t j = 1; j < obs.clique.size(); ++j) {
      const RobotState& o = obs.clique[j].state;
      if ((self.state.p - o.p).norm() - own - reach * o.v.norm() - 2.0 * lim.radius < slack)
        w.threat_robots.push_back(static_cast<int>(j));
    }
    for (size_t k = 0; k < self.obstacles.size(); ++k) {
      const BetaPoint& b = self.obstacles[k];
      const double safe = b.dynamic ? lim.radius + b.radius : lim.radius;
      const double moves = b.dynamic ? reach * b.v.norm() : 0.0;
      if ((self.state.p - b.p).norm() - own - moves - safe < slack) w.threat_obstacles.push_back(static_cast<int>(k));
    }
  }

  double clearance(const Observation& obs, const Vec3& u) const {
    const Workspace& w = *ws_;
    const Agent& self = obs.clique[0];
    const Limits& lim = obs.limits;
    const double dt = obs.dt > 0.0 ? obs.dt : 0.05;
    const int steps = filter_steps(obs);
    RobotState x = self.state;
    const Vec3& p = x.p;
    double c = std::numeric_limits<double>::infinity();
    for (int k = 1; k <= steps; ++k) {
      x = plant_.step(x, u, dt).next;  // the host's own plant
      const double tau = k * dt;
      for (int j : w.threat_robots) {
        const RobotState& o = obs.clique[static_cast<size_t>(j)].state;
        c = std::min(c, (p - (o.p + tau * o.v)).norm() - 2.0 * lim.radius);
      }
      for (int kb : w.threat_obstacles) {
        const BetaPoint& b = self.obstacles[static_cast<size_t>(kb)];
        const Vec3 q = b.dynamic ? Vec3(b.p + tau * b.v) : b.p;
        const double safe = b.dynamic ? lim.radius + b.radius : lim.radius;
        c = std::min(c, (p - q).norm() - safe);
      }
    }
    return c;
  }

  double horizon_ = 0.15;
  Plant plant_;  // the scene's motion model: predictions integrate exactly as the host does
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
  double memory_mib_ = 1024.0;  // inference.memory_mib
  std::shared_ptr<CliqueCache> shared_;  // the group's, when share_cliques
  struct Scratch {
    Workspace ws;
    CliqueCache cache;  // private: for calls that do not share
  };
  std::shared_ptr<ScratchPool<Scratch>> scratch_;  // the group's, one per thread
  Workspace* ws_ = nullptr;                        // the leased scratch's, during a call
  // Cliques the scratch is sized for: the host reserves 64 neighbours per
  // robot; robots packed at the lattice spacing see about 30 within r_s.
  static constexpr int kReservedClique = 65;
  const Plugin* current_ = nullptr;  // the nested plugin being called, for fault messages
  static constexpr double kGuard = 1.2345678901234567e300;  // no control is ever this large
};

}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::GrfPredictive, "grf_predictive",
                  "the paper's heuristic predictive controller: GRF energies, candidate sampler, mean-field inference")
