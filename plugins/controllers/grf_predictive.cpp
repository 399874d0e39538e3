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
//     within r_s of each other (coupling neighbours_within_rs) or per pair of
//     the clique (whole_clique, Algorithm 1's psi_two), from the energies that
//     are pairwise;
//  3. mean-field coordinate ascent (gibbsflock/mean_field.hpp);
//  4. u* = U_i[argmax q_i], lowest index on ties.
// Optional hard safety filter on robot i's candidates (gibbsflock/safety_filter.hpp).
// The clique model (gibbsflock/clique_model.hpp) takes member blocks and pair
// matrices from a CliqueCache: the group's one (share_cliques, exact
// perception) so that each is computed once per step for the whole group, or
// a private one; what they may take is inference.memory_mib
// (gibbsflock/memory_budget.hpp). The private cache and the workspace are
// scratch leased per call from the group's ScratchPool (one per thread), sized
// at configure time for cliques of up to min(group, 65) members and the most
// obstacles a robot can perceive; a larger clique grows them, at least
// doubling.
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/clique_cache.hpp"
#include "gibbsflock/clique_model.hpp"
#include "gibbsflock/controller.hpp"
#include "gibbsflock/energy.hpp"
#include "gibbsflock/mean_field.hpp"
#include "gibbsflock/memory_budget.hpp"
#include "gibbsflock/reference.hpp"
#include "gibbsflock/safety_filter.hpp"
#include "gibbsflock/sampler.hpp"
#include "gibbsflock/scratch_pool.hpp"
#include "grf_trace.hpp"

namespace gibbsflock {

class GrfPredictive final : public Controller {
 public:
  static const ParamBindings<GrfPredictive>& bindings() {
    static const ParamBindings<GrfPredictive> b{
        {ParamSpec::positive("horizon", 0.15, "s",
                             "prediction horizon H: a candidate is held for H, energies are evaluated at t + H"),
         &GrfPredictive::horizon_},
        {ParamSpec::section("inference", Inference::bindings().specs(), "mean-field inference (Algorithm 1)"),
         &GrfPredictive::inference_},
        {ParamSpec::plugin("sampler", "sampler", "candidate controls of every clique member"),
         [](GrfPredictive& c, const PluginEntry& e, const BuildContext& ctx) { c.sampler_ = ctx.create<Sampler>(e); }},
        {ParamSpec::plugin_list("energies", "energy", "potential-energy terms (unary and pairwise)"),
         [](GrfPredictive& c, const std::vector<PluginEntry>& entries, const BuildContext& ctx) {
           c.energies_ = create_energies(ctx, entries);
         }},
        {ParamSpec::choice("neighbor_model", "full_set", {"full_set", "current_input"},
                           "full_set: every member gets its own candidate set from its own u_g; current_input: "
                           "neighbours hold their last input (point masses), q_i is one softmax"),
         [](GrfPredictive& c, const std::string& model) { c.current_input_ = model == "current_input"; }},
        {ParamSpec::boolean("braking_candidate", false,
                            "every member's candidate set also holds full braking -u_max v/|v| (when |v| > 0), "
                            "which the sampler's cone around u_g lacks when u_g points into an approaching "
                            "robot (docs/deviations.md); not in the paper"),
         &GrfPredictive::braking_candidate_},
        {ParamSpec::choice("coupling", "neighbours_within_rs", {"neighbours_within_rs", "whole_clique"},
                           "which pairs of clique members the pairwise energies couple in the mean field: "
                           "neighbours_within_rs = those within r_s of each other; whole_clique = every pair of "
                           "robot i's clique, as Algorithm 1's psi_two sums (docs/deviations.md, \"Readings\")"),
         [](GrfPredictive& c, const std::string& coupling) { c.whole_clique_ = coupling == "whole_clique"; }},
        {ParamSpec::section("safety_filter", SafetyFilter::bindings().specs(),
                            "hard safety filter (docs/algorithm.md, Known weakness); off in the paper"),
         [](GrfPredictive& c, const Params& section, const BuildContext& ctx) {
           c.filter_.configure(section, ctx.scene().dt);
         }},
        {ParamSpec::boolean("share_cliques", true,
                            "with exact perception, compute each member block (candidates, predicted states, unary "
                            "energies) and each pair matrix once per step for the whole group and reuse it in every "
                            "clique holding it; the controls are identical either way. A step shares only while the "
                            "last sharing step reused at least 10 % of its work (else 19 steps compute alone, then "
                            "it measures again)")
             .not_tunable(),
         &GrfPredictive::share_cliques_},
        {ParamSpec::section("trace", GrfTrace::bindings().specs(),
                            "debug trace: one JSON line per robot and traced step (grf_trace.hpp); off by default"),
         &GrfPredictive::trace_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    const SceneInfo& scene = ctx.scene();
    bindings().apply(p, *this, ctx);
    plant_ = scene.plant;
    if (horizon_ < scene.dt) {
      std::ostringstream msg;
      msg << "the prediction horizon (" << horizon_ << " s) is shorter than time.dt (" << scene.dt
          << " s): a candidate is held for a whole step, so H >= dt";
      p.fail("horizon", msg.str());
    }
    options_.tolerance = inference_.tolerance;
    options_.max_iterations = inference_.max_iterations;
    pairwise_.clear();
    for (const auto& e : energies_)
      if (e->is_pairwise()) pairwise_.push_back(e.get());
    // Spare columns per member block: the filter's braking fallback, the braking candidate.
    capacity_ = std::max(1, sampler_->capacity()) + (filter_.enabled() ? 1 : 0) + (braking_candidate_ ? 1 : 0);
    budget_ = MemoryBudget(inference_.memory_mib, capacity_);
    // Checked before anything is sized by the capacity: a grid of 360 x 360
    // directions and 100 magnitudes would otherwise reserve gigabytes here
    // and ask for petabytes at the first pair. The largest pair that can
    // occur: none without pairwise energies or in a group of one; robot i's
    // candidates against a neighbour's held input with current_input.
    const int c_call = std::clamp(scene.group_count, 1, kReservedClique);
    const bool pairs_possible = !pairwise_.empty() && scene.group_count != 1;
    const int64_t pair_entries = !pairs_possible ? 0 : int64_t{capacity_} * (current_input_ ? 1 : capacity_);
    const std::string too_large = budget_.configure_error(c_call, pair_entries, filter_.enabled(), current_input_);
    if (!too_large.empty()) p.fail("sampler", too_large);
    reserve_scratch(ctx, c_call, pairs_possible, static_cast<size_t>(pair_entries));
    // The shared cache holds a whole step of the group: sized for cliques of
    // min(group, 13) members on average, and limited (CliqueCache::limit).
    shared_.reset();
    if (share_cliques_) {
      shared_ = std::static_pointer_cast<CliqueCache>(
          ctx.group_shared("grf_predictive/clique_cache", [] { return std::make_shared<CliqueCache>(); }));
      const size_t g = static_cast<size_t>(std::max(1, scene.group_count));
      const auto step = cache_blocks(static_cast<size_t>(std::clamp(scene.group_count, 1, 13)), pairs_possible);
      shared_->reserve(g * step[0], g * step[1], static_cast<size_t>(capacity_), g * step[2],
                       static_cast<size_t>(pair_entries));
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
      if (shared_ != nullptr && obs.snapshot != 0 && CliqueModel::distinct_ids(obs) && shared_->shares(obs.snapshot)) {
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
  // Member block variants (part of the cache key).
  enum Variant : int32_t { kSampled = 0, kHeldInput = 1, kFiltered = 2 };
  struct References {
    ReferenceSample now, predicted;  // x_r(t), x_r(t + H)
  };

  // Algorithm 1 with the member and pair blocks taken from `cache`: the
  // group's (shared) or a private one (leased empty for this call). Both run
  // the same code on the same data, so the result is identical.
  // Returns false (u unset) if the shared cache refused a claim.
  bool compute_inner(const Observation& obs, ControlReport& report, CliqueCache& cache, uint64_t snapshot,
                     bool shared, Vec3& u) {
    current_ = nullptr;  // a refused shared attempt may have stopped inside a plugin's turn
    report = ControlReport{};
    if (obs.clique.empty()) {
      u = Vec3::Zero();
      return true;
    }
    if (obs.reference == nullptr) throw std::invalid_argument("grf_predictive: the observation has no reference");
    Workspace& w = *ws_;
    w.prepare(obs, capacity_);
    const References refs{obs.reference->sample(obs.t), obs.reference->sample(obs.t + horizon_)};
    CliqueModel& model = w.model;
    model.begin(obs, cache, snapshot, shared, whole_clique_);  // who perceives whom (at t), and in which order
    const int c = model.size();

    // 1-2a. Member blocks: heuristic, candidates, predicted states, unary
    // energies. Their memory is checked as they come (a dense clique of large
    // blocks is stopped after one block too many, not after all of them).
    int64_t so_far = 0;
    for (int h = 0; h < c; ++h) {
      const int nn = model.neighbours(h);
      const Variant variant = (h != 0 && current_input_) ? kHeldInput : kSampled;
      const bool claimed = model.member(h, variant, nn, [&](MemberBlock& block) {
        compute_member(obs, h, nn, variant, 0, refs, Vec3::Zero(), Vec3::Zero(), block, cache);
      });
      if (!claimed) return false;
      budget_.check_members(c, so_far += model.block(h).count);
    }
    if (filter_.enabled() && !filter_own(obs, refs, model, cache)) return false;
    // The memory of the pair matrices, before the mean field is sized or any pair is claimed.
    const int64_t total = model.count_candidates();
    int64_t pairs = -1;
    const int64_t pair_doubles = pairwise_.empty() ? 0 : model.pair_doubles(pairs);
    budget_.check_call(c, total, pair_doubles, pairs);

    // 2b. Pairwise matrices of the coupled members.
    w.mf.reset(model.counts());
    for (int h = 0; h < c; ++h) w.mf.unary(h) = model.block(h).unary();
    if (!pairwise_.empty() && !model.pairs(w.mf, [&](PairBlock& block) { pair_energies(block); })) return false;

    // 3-4. Mean field, then the most probable own candidate.
    current_ = nullptr;
    const MeanFieldResult r = w.mf.solve(options_);
    const int best = w.mf.argmax(0);
    if (trace_.active(obs.step)) write_trace(obs, refs, model);
    report.candidates = total;
    report.iterations = r.sweeps;
    report.energy_evaluations = model.evaluations();
    report.reused_evaluations = model.reused();
    u = model.block(0).controls().col(best);
    return true;
  }

  // Fills member h's block: its heuristic from its first `nn` neighbours
  // (variants kSampled, kHeldInput) or the given one (kFiltered), its
  // candidates (sampled; its last input; or the first `given` columns of
  // w.fu), the predicted states at t + H with the candidate held for H,
  // exactly one plant step of length H (velocity scaled to v_max, position
  // moved with the acceleration actually applied, as the simulator does), and
  // the unary energies (obstacles perceived at t, dynamic ones moved by H v;
  // reference x_r(t + H)). Computed in the workspace's scratch, then published.
  void compute_member(const Observation& obs, int h, int nn, Variant variant, int given, const References& refs,
                      Vec3 u_g, Vec3 u_avoid, MemberBlock& block, CliqueCache& cache) {
    Workspace& w = *ws_;
    const Agent& a = obs.clique[static_cast<size_t>(h)];
    const Limits& lim = obs.limits;
    const double h_pred = horizon_;
    if (variant != kFiltered) {
      const HeuristicInput hin{a, w.model.neighbour_states(nn), refs.now, lim};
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
      n = sample_checked(u_g, lim.u_max, w.su, capacity_ - (braking_candidate_ ? 1 : 0));
      // The cone around u_g holds no candidate that slows the member down
      // when u_g points into an approaching robot (docs/deviations.md).
      const double speed = a.state.v.norm();
      if (braking_candidate_ && speed > kMovingSpeed) w.su.col(n++) = (-lim.u_max / speed) * a.state.v;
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
    const UnaryInput uin{a, std::span<const BetaPoint>(w.obstacles.data(), obst), refs.predicted, h_pred, u_g, u_avoid, lim};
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

  // The sampler's candidates for u_g in the first columns of `buffer`, at
  // most `columns` of them. A guard column right after those catches a
  // sampler that writes past its capacity (the buffer has one spare column).
  int sample_checked(const Vec3& u_g, double u_max, Eigen::Matrix3Xd& buffer, int columns) {
    current_ = sampler_.get();
    buffer.col(columns).setConstant(kGuard);
    const int n = sampler_->sample(u_g, u_max, buffer.leftCols(columns));
    if (!(buffer.col(columns).array() == kGuard).all())
      throw std::logic_error("grf_predictive: sampler '" + sampler_->type_name() +
                             "' wrote past its candidate buffer (capacity " + std::to_string(columns) + " columns)");
    if (n < 1 || n > columns)
      throw std::logic_error("grf_predictive: sampler '" + sampler_->type_name() + "' wrote " + std::to_string(n) +
                             " candidates (capacity " + std::to_string(columns) + ")");
    return n;
  }

  // The safety filter acts on robot i's own candidates. When it keeps all of
  // them the sampled block stands; otherwise robot i gets a block of its own.
  // Returns false if the cache refused the claim.
  bool filter_own(const Observation& obs, const References& refs, CliqueModel& model, CliqueCache& cache) {
    Workspace& w = *ws_;
    const MemberBlock& self = model.block(0);
    w.fu.leftCols(self.count) = self.controls();
    const int n = filter_.apply(obs, plant_, w.fu, self.count, w.filter, [this, &obs](Eigen::Matrix3Xd& fu) {
      const int m = sample_checked(Vec3::Zero(), obs.limits.u_max, fu, capacity_ - 1);  // the full grid
      current_ = nullptr;
      return m;
    });
    if (n == self.count && w.fu.leftCols(n) == self.controls()) return true;
    return model.member(0, kFiltered, model.neighbour_keys(0), [&](MemberBlock& block) {
      compute_member(obs, 0, 0, kFiltered, n, refs, self.u_g, self.u_avoid, block, cache);
    });
  }

  void write_trace(const Observation& obs, const References& refs, CliqueModel& model) {
    std::vector<const Energy*> energies;
    for (const auto& e : energies_) energies.push_back(e.get());
    const int nn = model.neighbours(0);
    grf_trace::write({obs, plant_, horizon_, refs.predicted, model, ws_->mf, energies, trace_},
                     model.neighbour_states(nn));
  }

  // The pairwise energies of two members' candidates (rows: block.a's).
  void pair_energies(PairBlock& block) {
    auto psi = block.matrix();
    psi.setZero();
    for (const Energy* e : pairwise_) {
      current_ = e;
      e->add_pairwise(block.a->positions(), block.a->velocities(), block.b->positions(), block.b->velocities(), psi);
    }
    if (!psi.allFinite()) throw std::runtime_error("returned a non-finite pairwise energy");
  }

  struct Workspace {
    Eigen::Matrix3Xd su, sp, sv;  // one member's candidates and predicted states (scratch; su has a guard column)
    Eigen::VectorXd sphi;         // its unary energies
    Eigen::Matrix3Xd fu;          // robot i's candidates through the safety filter (a guard column)
    std::vector<BetaPoint> obstacles;  // one member's, moved to t + H
    CliqueModel model;
    SafetyFilter::Scratch filter;
    int filter_steps = 0;  // the filter's check, in steps of dt (0: no filter)
    MeanField mf;

    // Buffers for cliques of `members` members of up to `capacity` candidates
    // that perceive up to `obstacle_points` obstacles each; only ever growing.
    void size_for(size_t members, int capacity, size_t obstacle_points) {
      grow(su, capacity + 1);
      grow(sp, capacity);
      grow(sv, capacity);
      if (sphi.size() < capacity) sphi.resize(capacity);
      grow(fu, capacity + 1);
      model.reserve(members);
      filter.reserve(capacity, members, obstacle_points, filter_steps);
      grow(obstacles, obstacle_points);
    }

    // At configure time, for the expected largest clique.
    void reserve(int members, int capacity, int obstacle_points) {
      size_for(static_cast<size_t>(members), capacity, static_cast<size_t>(obstacle_points));
      mf.reserve(members, capacity);
    }

    // Every call, for the actual clique.
    void prepare(const Observation& obs, int capacity) {
      size_t n_obst = 0;
      for (const Agent& a : obs.clique) n_obst = std::max(n_obst, a.obstacles.size());
      size_for(obs.clique.size(), capacity, n_obst);
    }
  };
  struct Scratch {
    Workspace ws;
    CliqueCache cache;  // private: for calls that do not share
  };

  // Member blocks, pair blocks and neighbour keys one call of a clique of c
  // members makes: every member and robot i's filtered one, every pair.
  static std::array<size_t, 3> cache_blocks(size_t c, bool pairs_possible) {
    return {c + 1, pairs_possible ? c * (c - 1) / 2 : 0, (c + 1) * (c - 1)};
  }

  // Scratch (workspace, mean field, private cache) is leased per call from
  // the group's pool, one per thread, so it can be sized here for any clique
  // up to kReservedClique members (or the whole group) and the most
  // obstacles a robot can perceive: no step allocates, and memory is
  // threads x one clique.
  void reserve_scratch(const BuildContext& ctx, int c_call, bool pairs_possible, size_t pair_entries) {
    const int capacity = capacity_, obstacles = std::max(0, ctx.scene().max_obstacle_points);
    const size_t cap = static_cast<size_t>(capacity_);
    const auto call = cache_blocks(static_cast<size_t>(c_call), pairs_possible);
    scratch_ = std::static_pointer_cast<ScratchPool<Scratch>>(
        ctx.group_shared("grf_predictive/scratch", [] { return std::make_shared<ScratchPool<Scratch>>(); }));
    const int filter_steps = filter_.enabled() ? filter_.steps_for(ctx.scene().dt) : 0;
    scratch_->reserve(ctx.scene().threads, [=](Scratch& s) {
      s.ws.filter_steps = filter_steps;
      s.ws.reserve(c_call, capacity, obstacles);
      s.cache.reserve(call[0], call[1], cap, call[2], pair_entries);
    });
  }

  // The `inference` section.
  struct Inference {
    double tolerance = 1e-6;
    int max_iterations = 50;
    double memory_mib = 1024;
    static const ParamBindings<Inference>& bindings() {
      static const ParamBindings<Inference> b{
          {ParamSpec::positive("tolerance", 1e-6, "", "stop when a sweep changes no q by this much or more"),
           &Inference::tolerance},
          {ParamSpec::integer("max_iterations", 50, 1, 100000, "most mean-field sweeps per step").not_tunable(),
           &Inference::max_iterations},
          {ParamSpec::real("memory_mib", 1024, "MiB", 0.0, 1 << 20,
                           "most memory one call may take for its pair matrices (candidates x candidates "
                           "doubles per coupled pair of clique members) and candidate buffers; per "
                           "concurrent call, and each thread's scratch keeps the largest it has needed. A "
                           "configuration whose largest possible pair (with the scratch sized at configure) "
                           "exceeds it is an error, and so is a clique needing more at run time")
               .open_lower()
               .not_tunable(),
           &Inference::memory_mib},
      };
      return b;
    }
  };

  double horizon_ = 0.15;
  Inference inference_;
  bool share_cliques_ = true;
  bool braking_candidate_ = false;
  GrfTrace trace_;
  Plant plant_;  // the scene's motion model: predictions integrate exactly as the host does
  MeanFieldOptions options_;
  Owned<Sampler> sampler_;
  std::vector<Owned<Energy>> energies_;
  std::vector<const Energy*> pairwise_;
  bool current_input_ = false;
  bool whole_clique_ = false;
  SafetyFilter filter_;
  int capacity_ = 1;
  MemoryBudget budget_;  // inference.memory_mib
  std::shared_ptr<CliqueCache> shared_;  // the group's, when share_cliques
  std::shared_ptr<ScratchPool<Scratch>> scratch_;  // the group's, one per thread
  Workspace* ws_ = nullptr;                        // the leased scratch's, during a call
  // Cliques the scratch is sized for: the host reserves 64 neighbours per
  // robot; robots packed at the lattice spacing see about 30 within r_s.
  static constexpr int kReservedClique = 65;
  const Plugin* current_ = nullptr;  // the nested plugin being called, for fault messages
  static constexpr double kMovingSpeed = 1e-9;  // m/s: below it a member has no braking direction
  static constexpr double kGuard = 1.2345678901234567e300;  // no control is ever this large
};

}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::GrfPredictive, "grf_predictive",
                  "the paper's heuristic predictive controller: GRF energies, candidate sampler, mean-field inference")
