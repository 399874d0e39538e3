// vasarhelyi: the flocking model of Vasarhelyi et al., "Optimized flocking of
// autonomous drones in confined environments", Sci. Robot. 3 (2018), as the
// seed paper's second baseline, adapted to the double integrator
// (docs/baselines.md, "Vasarhelyi, adapted to the double integrator", and
// "Derivations").
//
// The model computes a desired velocity
//   v~_d = v_nav + sum_j v_rep_ij + sum_j v_frict_ij + sum_s v_shill_is
//   v_d  = v~_d / |v~_d| min(|v~_d|, v_max)                             (the cutoff)
// and the robot is commanded u = sat_umax((v_d - v_i)/tau), tau >= dt, which keeps
// |v+| <= v_max exactly (v+ is a convex combination of v_i and v_d).
//
//  repulsion   v_rep_ij   = p_rep (r0_rep - r_ij) (r_i - r_j)/r_ij              if r_ij < r0_rep
//  alignment   v_frict_ij = C_frict (v_ij - vmax_ij) (v_j - v_i)/v_ij           if v_ij > vmax_ij,
//              v_ij = |v_i - v_j|, vmax_ij = max(v_frict, D(r_ij - r0_frict, a_frict, p_frict))
//              (the paper's and robotsim's sign; SwarmLab's is inverted and is not ported)
//  shill       v_shill_is = (v_is - vmax_is) (v_s - v_i)/v_is                   if v_is > vmax_is,
//              v_is = |v_i - v_s|, vmax_is = D(r_is - r0_shill, a_shill, p_shill), no slack,
//              v_s = v_shill n (n from the obstacle to the agent) on each static beta-point;
//              other-group robots / moving spheres: a shill on the sphere's surface with
//              v_s = v_o + v_shill n and the signed surface distance (negative inside: full braking)
//  D(r, a, p)  = 0 (r <= 0), r p (0 < r p < a/p), sqrt(2 a r - a^2/p^2) otherwise
//  navigation  v_nav = v_r + e/|e| min(v_nav_max, k_track |e|), e = p_r - p_i  (replaces the
//              self-propulsion term: the seed's robots follow a moving reference)
//
// Neighbours: obs.clique[1..] (same group within r_s) closer than r_cluster.
// k_n: no analogue in the model; by default a no-op (k_n_target: none); with
// k_n_target: r0_rep the repulsion range becomes k_n r0_rep while at least two
// static beta-points are perceived (docs/baselines.md, "Dense obstacles (k_n)").
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/controller.hpp"
#include "gibbsflock/reference.hpp"

namespace gibbsflock {
namespace {

constexpr double kTiny = 1e-9;  // [m] or [m/s]: below this a vector has no direction

// The braking curve D(r, a, p): the largest speed from which one stops within r.
struct BrakingCurve {
  double p = 0.3;  // slope [1/s]
  double a = 0.2;  // deceleration [m/s^2]

  double at(double r) const {
    if (r <= 0.0 || a <= 0.0 || p <= 0.0) return 0.0;
    if (r * p < a / p) return r * p;
    return std::sqrt(2.0 * a * r - a * a / (p * p));
  }
};

Vec3 tie_break(int32_t self, int32_t other) {
  if (self == other) return Vec3::Zero();
  return self < other ? Vec3(-Vec3::UnitX()) : Vec3::UnitX();  // direction away from the other agent
}

class Vasarhelyi final : public Controller {
 public:
  static const ParamBindings<Vasarhelyi>& bindings() {
    const double inf = std::numeric_limits<double>::infinity();
    static const ParamBindings<Vasarhelyi> b{
        {ParamSpec::positive("r0_rep", 0.421, "m", "repulsion range between robot centres"), &Vasarhelyi::r0_rep_},
        {ParamSpec::positive("r_cluster", 0.4631, "m", "interaction range: neighbours closer than this interact"),
         &Vasarhelyi::r_cluster_},
        {ParamSpec::real("p_rep", 3.0, "1/s", 0.0, inf, "repulsion gain (linear in r0_rep - r)"),
         &Vasarhelyi::p_rep_},
        {ParamSpec::real("r0_frict", 0.3, "m", 0.0, inf, "alignment stopping point of the braking curve"),
         &Vasarhelyi::r0_frict_},
        {ParamSpec::choice("r0_frict_mode", "absolute", {"absolute", "offset"},
                           "absolute: D(r - r0_frict) (SwarmLab); offset: D(r - r0_rep - r0_frict) (robotsim)"),
         [](Vasarhelyi& c, const std::string& mode) { c.frict_offset_ = mode == "offset"; }},
        {ParamSpec::real("k_n", 1.6, "", 1.0, inf, "dense-obstacle factor (used only with k_n_target: r0_rep)"),
         &Vasarhelyi::k_n_},
        {ParamSpec::choice("k_n_target", "none", {"none", "r0_rep"},
                           "none: k_n has no analogue (default); r0_rep: r0_rep -> k_n r0_rep among >= 2 static points"),
         [](Vasarhelyi& c, const std::string& target) { c.k_n_rep_ = target == "r0_rep"; }},
        {ParamSpec::real("C_frict", 0.25, "", 0.0, inf, "alignment gain on the excess velocity difference"),
         &Vasarhelyi::C_frict_},
        {ParamSpec::real("v_frict", 0.1, "m/s", 0.0, inf, "alignment slack: tolerated velocity difference"),
         &Vasarhelyi::v_frict_},
        {ParamSpec::real("p_frict", 0.3, "1/s", 0.0, inf, "alignment braking-curve slope"),
         &Vasarhelyi::frict_curve_, &BrakingCurve::p},
        {ParamSpec::real("a_frict", 0.2, "m/s^2", 0.0, inf, "alignment braking-curve deceleration"),
         &Vasarhelyi::frict_curve_, &BrakingCurve::a},
        {ParamSpec::real("r0_shill", 0.1, "m", 0.0, inf, "shill stopping distance from the obstacle surface"),
         &Vasarhelyi::r0_shill_},
        {ParamSpec::real("v_shill", 0.1, "m/s", 0.0, inf, "shill agent speed, away from the obstacle"),
         &Vasarhelyi::v_shill_},
        {ParamSpec::real("p_shill", 0.3, "1/s", 0.0, inf, "shill braking-curve slope"),
         &Vasarhelyi::shill_curve_, &BrakingCurve::p},
        {ParamSpec::real("a_shill", 0.2, "m/s^2", 0.0, inf, "shill braking-curve deceleration"),
         &Vasarhelyi::shill_curve_, &BrakingCurve::a},
        {ParamSpec::choice("dynamic_obstacles", "shill", {"shill", "repulsion"},
                           "other-group robots / moving spheres: a shill on their surface moving with them, or "
                           "robot repulsion only (p_rep, r0_rep; no alignment)"),
         [](Vasarhelyi& c, const std::string& model) { c.dyn_shill_ = model == "shill"; }},
        {ParamSpec::positive("v_max", 0.3, "m/s", "cutoff speed of v_d (not in the paper: v_max; never above the robot's)"),
         &Vasarhelyi::v_max_},
        {ParamSpec::real("k_track", 0.5, "1/s", 0.0, inf,
                         "reference tracking gain replacing self-propulsion (not in the paper: inferred)"),
         &Vasarhelyi::k_track_},
        {ParamSpec::real("v_nav_max", 0.3, "m/s", 0.0, inf, "bound of the tracking correction (not in the paper: v_max)"),
         &Vasarhelyi::v_nav_max_},
        {ParamSpec::positive("tau", 0.05, "s",
                             "velocity-to-acceleration time constant, >= dt (not in the paper: dt, as SwarmLab)"),
         &Vasarhelyi::tau_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    bindings().apply(p, *this);
    const double dt = ctx.scene().dt;
    if (tau_ < dt * (1.0 - 1e-12))
      p.fail("tau", "tau must be at least the scene's dt = " + std::to_string(dt) +
                        " s, or a step overshoots v_d (and may break |v| <= v_max)");
  }

  Vec3 compute(const Observation& obs, ControlReport& report) override {
    report.candidates = 1;
    if (obs.clique.empty()) return Vec3::Zero();
    if (obs.reference == nullptr) throw std::logic_error("vasarhelyi: observation without a reference");
    const Agent& self = obs.clique[0];
    const Vec3& ri = self.state.p;
    const Vec3& vi = self.state.v;

    // Navigation (in place of self-propulsion).
    const ReferenceSample ref = obs.reference->sample(obs.t);
    Vec3 vd = ref.v;
    const Vec3 e = ref.p - ri;
    const double en = e.norm();
    if (en > kTiny) vd += (std::min(v_nav_max_, k_track_ * en) / en) * e;

    int statics = 0;
    for (const BetaPoint& b : self.obstacles) statics += b.dynamic ? 0 : 1;
    const double r0_rep = (k_n_rep_ && statics >= 2) ? k_n_ * r0_rep_ : r0_rep_;
    const double r0_frict = frict_offset_ ? r0_rep_ + r0_frict_ : r0_frict_;

    // Repulsion and alignment with same-group neighbours.
    for (size_t k = 1; k < obs.clique.size(); ++k) {
      const Agent& nb = obs.clique[k];
      const Vec3 rij = ri - nb.state.p;
      const double r = rij.norm();
      if (r >= r_cluster_) continue;
      if (r < r0_rep) vd += p_rep_ * (r0_rep - r) * (r > kTiny ? Vec3(rij / r) : tie_break(self.id, nb.id));
      const Vec3 dv = nb.state.v - vi;
      const double vij = dv.norm();
      const double slack = std::max(v_frict_, frict_curve_.at(r - r0_frict));
      if (vij > slack) vd += C_frict_ * (vij - slack) / vij * dv;
    }

    // Shill agents on obstacles.
    for (const BetaPoint& b : self.obstacles) {
      const Vec3 off = ri - b.p;
      const double c = off.norm();
      if (!b.dynamic && b.radius <= 0.0) {
        const Vec3 n = c > kTiny ? Vec3(off / c) : Vec3(Vec3::Zero());  // at the point: a shill at rest
        vd += shill(vi, v_shill_ * n, c);
      } else {
        const Vec3 n = c > kTiny ? Vec3(off / c) : Vec3(Vec3::UnitX());
        if (dyn_shill_) {
          vd += shill(vi, b.v + v_shill_ * n, c - b.radius);  // signed: negative inside the sphere
        } else {
          // Robot repulsion from the sphere, at the distance a robot centre would have.
          const double r = c - b.radius + obs.limits.radius;
          if (r < r0_rep) vd += p_rep_ * (r0_rep - r) * n;
        }
      }
    }

    // Cutoff at v_max, keeping the direction.
    const double v_cut = std::min(v_max_, obs.limits.v_max);
    const double vn = vd.norm();
    if (vn > v_cut) vd *= v_cut / vn;

    Vec3 u = (vd - vi) / std::max(tau_, obs.dt);
    const double un = u.norm();
    if (un > obs.limits.u_max) u *= obs.limits.u_max / un;
    return u;
  }

 private:
  Vec3 shill(const Vec3& vi, const Vec3& vs, double dist) const {
    const Vec3 dv = vs - vi;
    const double vis = dv.norm();
    const double allowed = shill_curve_.at(dist - r0_shill_);
    if (vis > allowed && vis > kTiny) return (vis - allowed) / vis * dv;
    return Vec3::Zero();
  }

  double r0_rep_ = 0.421, r_cluster_ = 0.4631, p_rep_ = 3.0, r0_frict_ = 0.3, k_n_ = 1.6;
  bool frict_offset_ = false, k_n_rep_ = false, dyn_shill_ = true;
  double C_frict_ = 0.25, v_frict_ = 0.1;
  BrakingCurve frict_curve_;
  double r0_shill_ = 0.1, v_shill_ = 0.1;
  BrakingCurve shill_curve_;
  double v_max_ = 0.3, k_track_ = 0.5, v_nav_max_ = 0.3, tau_ = 0.05;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::Vasarhelyi, "vasarhelyi",
                  "Vasarhelyi 2018 flocking (repulsion, braking-curve alignment, shill agents) tracking a reference; "
                  "desired velocity turned into an acceleration")
