// olfati_saber: Algorithm 3 of Olfati-Saber, "Flocking for multi-agent dynamic
// systems: algorithms and theory", IEEE TAC 51(3), 2006, as the seed paper's
// first baseline (docs/baselines.md, "Olfati-Saber, Algorithm 3" and "Derivations").
//
//   u_i = u_alpha + u_beta + u_gamma                                   (an acceleration)
//   u_alpha = c1_alpha sum_j phi_alpha(|q_j - q_i|_s) n_ij + c2_alpha sum_j a_ij (p_j - p_i)
//   u_beta  = c1_beta  sum_k phi_beta(|qh_k - q_i|_s) nh_k + c2_beta  sum_k b_ik (ph_k - p_i)
//   u_gamma = -c1_gamma sigma_1(q_i - q_r) - c2_gamma (p_i - p_r)
//
// with |z|_s = (sqrt(1 + eps |z|^2) - 1)/eps (the sigma-norm), n_ij = sigma_eps(q_j - q_i),
// a_ij = rho_h(|q_j - q_i|_s / r_a), b_ik = rho_hb(|qh_k - q_i|_s / d_b),
// phi_alpha(z) = rho_h(z / r_a) phi(z - d_a), phi(z) = ((a+b) sigma_1(z+c) + a - b)/2,
// c = |a-b|/sqrt(4ab), phi_beta(z) = rho_hb(z / d_b) (sigma_1(z - d_b) - 1). Every distance
// parameter is Euclidean; r_a, d_a, d_b are their sigma-norms (docs/baselines.md,
// "Reading the paper's table").
//
// alpha-neighbours: obs.clique[1..] (same group, within r_s) closer than r_alpha.
// beta-agents (Sec. VII of the paper) from robot i's beta-points:
//  - static: the closest surface point as given (velocity 0); the beta-agent's
//    velocity is P p_i with P = I - a a^T, a = (q_i - qh)/|q_i - qh| (exact on a
//    face, an approximation on edges and vertices; docs/baselines.md, "Beta-agents");
//  - dynamic (other-group robots, moving spheres): a sphere of radius R moving
//    with v_o: qh = y + R a, ph = v_o + mu P (p_i - v_o), mu = min(1, R/|q_i - y|).
//  A beta-agent counts when |qh - q_i| < r_beta (Olfati's r', the perception
//  range of obstacles; not the seed's dynamic-obstacle radius, which each
//  BetaPoint carries).
// k_n: while robot i perceives at least two static beta-points, d_beta becomes
// k_n d_beta (for every beta-agent); d_alpha is unchanged (docs/baselines.md,
// "Dense obstacles (k_n)").
//
// Guards (docs/baselines.md, "Edge cases"): coincident agents get an id-ordered unit direction
// along x (the lower id is pushed to -x); an agent inside a dynamic sphere gets
// its beta direction flipped so that the repulsion points outward. An agent
// inside a static shape cannot be detected from its beta-point (the host gives
// the nearest surface point) and is not guarded; the host counts it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/controller.hpp"
#include "gibbsflock/reference.hpp"

namespace gibbsflock {
namespace {

constexpr double kTiny = 1e-9;  // [m] below this two points coincide

// ||z||_sigma of a Euclidean length.
double sigma_norm(double len, double eps) { return (std::sqrt(1.0 + eps * len * len) - 1.0) / eps; }
// The gradient sigma_eps(z) = z / sqrt(1 + eps |z|^2).
Vec3 sigma_grad(const Vec3& z, double eps) { return z / std::sqrt(1.0 + eps * z.squaredNorm()); }
double sigma_1(double z) { return z / std::sqrt(1.0 + z * z); }

// The bump function rho_h on [0, inf).
double bump(double z, double h) {
  if (z < 0.0) return 0.0;
  if (z < h) return 1.0;
  if (z <= 1.0) return 0.5 * (1.0 + std::cos(std::numbers::pi * (z - h) / (1.0 - h)));
  return 0.0;
}

// +e_x or -e_x by id order: the direction "towards j" for coincident agents.
Vec3 tie_break(int32_t self, int32_t other) {
  if (self == other) return Vec3::Zero();
  return self < other ? Vec3::UnitX() : Vec3(-Vec3::UnitX());
}

class OlfatiSaber final : public Controller {
 public:
  static const ParamBindings<OlfatiSaber>& bindings() {
    const double inf = std::numeric_limits<double>::infinity();
    static const ParamBindings<OlfatiSaber> b{
        {ParamSpec::positive("d_alpha", 0.421, "m", "desired inter-agent distance d (Euclidean; sigma-norm taken inside)"),
         &OlfatiSaber::d_a_},
        {ParamSpec::positive("r_alpha", 0.4631, "m", "alpha interaction range r (Euclidean), r > d"),
         &OlfatiSaber::r_a_},
        {ParamSpec::positive("d_beta", 0.421, "m", "desired agent-obstacle distance d' (Euclidean); phi_beta = 0 beyond"),
         &OlfatiSaber::d_b_},
        {ParamSpec::positive("r_beta", 0.4631, "m",
                             "Olfati's r': beta-agents closer than this count (Euclidean; not the obstacle radius)"),
         &OlfatiSaber::r_b_},
        {ParamSpec::real("k_n", 1.6, "", 1.0, inf, "d_beta factor while at least two static beta-points are perceived"),
         &OlfatiSaber::k_n_},
        {ParamSpec::positive("a", 8.0, "", "phi's attraction bound a (0 < a <= b)"), &OlfatiSaber::a_},
        {ParamSpec::positive("b", 10.0, "", "phi's repulsion bound b"), &OlfatiSaber::b_},
        {ParamSpec::real("h", 0.4, "", 0.0, 1.0, "bump parameter h of phi_alpha and a_ij").open_lower().open_upper(),
         &OlfatiSaber::h_},
        {ParamSpec::real("h_beta", 0.4, "", 0.0, 1.0, "bump parameter of phi_beta and b_ik (not in the paper: = h)")
             .open_lower()
             .open_upper(),
         &OlfatiSaber::h_b_},
        {ParamSpec::real("c1_alpha", 1.0, "", 0.0, inf, "alpha gradient gain"), &OlfatiSaber::c1a_},
        {ParamSpec::real("c2_alpha", 1.0, "", 0.0, inf, "alpha consensus (velocity matching) gain"),
         &OlfatiSaber::c2a_},
        {ParamSpec::real("c1_beta", 1.5, "", 0.0, inf, "beta gradient gain"), &OlfatiSaber::c1b_},
        {ParamSpec::real("c2_beta", 1.0, "", 0.0, inf, "beta consensus gain"), &OlfatiSaber::c2b_},
        {ParamSpec::real("c1_gamma", 0.4, "m/s^2", 0.0, inf, "navigation position gain (times the bounded sigma_1)"),
         &OlfatiSaber::c1g_},
        {ParamSpec::real("c2_gamma", 1.2649110640673518, "1/s", 0.0, inf,
                         "navigation velocity gain (not in the paper: 2 sqrt(c1_gamma), critical damping)"),
         &OlfatiSaber::c2g_},
        {ParamSpec::positive("epsilon", 0.1, "1/m", "sigma-norm parameter epsilon (not in the paper: Olfati's 0.1)"),
         &OlfatiSaber::eps_},
        {ParamSpec::boolean("pre_saturate", false,
                            "return u' = sat_umax((sat_vmax(v + dt u) - v)/dt), so the host's clipping never acts"),
         &OlfatiSaber::pre_saturate_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    plant_ = ctx.scene().plant;
    bindings().apply(p, *this);
    if (!(r_a_ > d_a_)) p.fail("r_alpha", "r_alpha must exceed d_alpha (the paper's kappa = r/d > 1)");
    if (a_ > b_) p.fail("a", "Olfati-Saber's phi needs 0 < a <= b");
    c_ = std::abs(a_ - b_) / std::sqrt(4.0 * a_ * b_);
    d_a_s_ = sigma_norm(d_a_, eps_);
    r_a_s_ = sigma_norm(r_a_, eps_);
  }

  Vec3 compute(const Observation& obs, ControlReport& report) override {
    report.candidates = 1;
    if (obs.clique.empty()) return Vec3::Zero();
    if (obs.reference == nullptr) throw std::logic_error("olfati_saber: observation without a reference");
    const Agent& self = obs.clique[0];
    const Vec3& qi = self.state.p;
    const Vec3& pi = self.state.v;
    Vec3 u = Vec3::Zero();

    // alpha: same-group neighbours.
    for (size_t k = 1; k < obs.clique.size(); ++k) {
      const Agent& nb = obs.clique[k];
      const Vec3 dq = nb.state.p - qi;
      const double dist = dq.norm();
      if (dist >= r_a_) continue;
      const double z = sigma_norm(dist, eps_);
      const Vec3 n_ij = dist > kTiny ? sigma_grad(dq, eps_) : tie_break(self.id, nb.id);
      u += c1a_ * phi_alpha(z) * n_ij + c2a_ * bump(z / r_a_s_, h_) * (nb.state.v - pi);
    }

    // beta: obstacles projected onto beta-agents.
    int statics = 0;
    for (const BetaPoint& b : self.obstacles) statics += b.dynamic ? 0 : 1;
    const double d_prime = statics >= 2 ? k_n_ * d_b_ : d_b_;
    const double d_b_s = sigma_norm(d_prime, eps_);
    for (const BetaPoint& b : self.obstacles) {
      Vec3 qh, ph;
      bool inside = false;
      if (!b.dynamic && b.radius <= 0.0) {
        qh = b.p;
        const Vec3 off = qi - qh;
        const double n = off.norm();
        ph = pi;  // P = I when the normal is undefined (agent on the point)
        if (n > kTiny) {
          const Vec3 a = off / n;
          ph = pi - a * a.dot(pi);
        }
      } else {
        // A sphere of radius R centred at y moving with v_o (static spheres: v_o = 0).
        const Vec3 off = qi - b.p;
        const double c = off.norm();
        const double R = b.radius;
        const Vec3 a = c > kTiny ? Vec3(off / c) : Vec3(Vec3::UnitX());
        qh = b.p + R * a;
        inside = c < R;
        const double mu = c > kTiny ? std::min(1.0, R / c) : 1.0;
        const Vec3 w = pi - b.v;
        ph = b.v + mu * (w - a * a.dot(w));
      }
      const Vec3 dq = qh - qi;
      const double dist = dq.norm();
      if (dist >= r_b_) continue;
      const double z = sigma_norm(dist, eps_);
      Vec3 nh = sigma_grad(dq, eps_);
      if (inside) nh = -nh;  // the repulsion must point out of the sphere
      u += c1b_ * phi_beta(z, d_b_s) * nh + c2b_ * bump(z / d_b_s, h_b_) * (ph - pi);
    }

    // gamma: navigational feedback to the group's reference.
    const ReferenceSample ref = obs.reference->sample(obs.t);
    const Vec3 e = qi - ref.p;
    u += -c1g_ * e / std::sqrt(1.0 + e.squaredNorm()) - c2g_ * (pi - ref.v);

    // What the host's plant would apply, so that its clipping never acts.
    if (pre_saturate_) u = plant_.step(RobotState{qi, pi}, u, obs.dt).u_applied;
    return u;
  }

 private:
  double phi(double z) const { return 0.5 * ((a_ + b_) * sigma_1(z + c_) + (a_ - b_)); }
  double phi_alpha(double z) const { return bump(z / r_a_s_, h_) * phi(z - d_a_s_); }
  double phi_beta(double z, double d_b_s) const { return bump(z / d_b_s, h_b_) * (sigma_1(z - d_b_s) - 1.0); }

  double eps_ = 0.1, d_a_ = 0.421, r_a_ = 0.4631, d_b_ = 0.421, r_b_ = 0.4631, k_n_ = 1.6;
  double a_ = 8.0, b_ = 10.0, c_ = 0.0, h_ = 0.4, h_b_ = 0.4;
  double c1a_ = 1.0, c2a_ = 1.0, c1b_ = 1.5, c2b_ = 1.0, c1g_ = 0.4, c2g_ = 1.2649110640673518;
  double d_a_s_ = 0.0, r_a_s_ = 0.0;
  bool pre_saturate_ = false;
  Plant plant_;  // the scene's motion model
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::OlfatiSaber, "olfati_saber",
                  "Olfati-Saber 2006 Algorithm 3 (alpha lattice + beta-agents + gamma navigation), acceleration output")
