// The energies' contracts (contracts.hpp): finite, additive, deterministic, and
// the heuristic as minus the gradient where an energy declares it.
#include <array>
#include <sstream>

#include "contract_support.hpp"

namespace gibbsflock::testing {

using namespace internal;

namespace {

// One random draw of what an energy sees for one clique member.
struct EnergyDraw {
  Limits limits;
  Agent member;
  std::vector<BetaPoint> now;    // obstacles at t (member.obstacles points here)
  std::vector<BetaPoint> moved;  // the same, dynamic ones moved to t + H
  std::vector<RobotState> neighbours;
  ReferenceSample ref_now, ref_h;
  double horizon = 0.15;
  Vec3 u_g = Vec3::Zero(), u_avoid = Vec3::Zero();
  Eigen::Matrix3Xd p, v;    // the member's candidate states at t + H
  Eigen::Matrix3Xd pb, vb;  // a neighbour's
  int trial = 0;

  HeuristicInput heuristic() const { return HeuristicInput{member, neighbours, ref_now, limits}; }
  UnaryInput unary() const { return UnaryInput{member, moved, ref_h, horizon, u_g, u_avoid, limits}; }
  std::string describe() const {
    std::ostringstream os;
    os << "trial " << trial << ": member p " << vec(member.state.p) << " v " << vec(member.state.v) << ", "
       << now.size() << " obstacle(s), " << neighbours.size() << " neighbour(s), reference p " << vec(ref_now.p)
       << ", " << p.cols() << " x " << pb.cols() << " candidates";
    return os.str();
  }
};

constexpr std::array<int, 6> kBlockSizes = {1, 2, 17, 64, 65, 130};
constexpr std::array<int, 3> kOtherSizes = {1, 5, 70};

void draw_energy(RandomInputs& rnd, const Limits& L, int trial, EnergyDraw& d) {
  d.limits = L;
  d.trial = trial;
  const bool degenerate = trial % 8 == 0;  // coincident points, a robot on its reference
  const Vec3 p0 = Vec3(4.0, 0.0, 1.5) + rnd.in_ball(1.0);
  const Vec3 v0 = rnd.in_ball(L.v_max);
  d.ref_now.p = degenerate ? p0 : Vec3(p0 + rnd.in_ball(2.0));
  d.ref_now.v = degenerate ? v0 : rnd.in_ball(L.v_max);
  d.ref_h.p = d.ref_now.p + d.horizon * d.ref_now.v;
  d.ref_h.v = d.ref_now.v;
  d.now.clear();
  const int n_obst = rnd.integer(0, 4);
  for (int k = 0; k < n_obst; ++k) {
    if (rnd.chance(0.6)) {
      d.now.push_back(static_point(degenerate && k == 0 ? p0 : Vec3(p0 + rnd.at_distance(0.02, 0.6)), k));
    } else {
      d.now.push_back(sphere(p0 + rnd.at_distance(0.1, 0.8), rnd.uniform(0.05, 0.2), rnd.in_ball(L.v_max), k));
    }
  }
  d.moved = d.now;
  for (BetaPoint& b : d.moved)
    if (b.dynamic) b.p += d.horizon * b.v;
  d.neighbours.clear();
  const int n_nb = rnd.integer(0, 4);
  for (int k = 0; k < n_nb; ++k)
    d.neighbours.push_back(
        RobotState{degenerate && k == 0 ? p0 : Vec3(p0 + rnd.at_distance(0.05, 0.9)), rnd.in_ball(L.v_max)});
  d.member = agent(0, p0, v0, std::span<const BetaPoint>(d.now.data(), d.now.size()), rnd.in_ball(L.u_max));
  d.u_g = rnd.in_ball(2.0 * L.u_max);
  d.u_avoid = rnd.chance(0.3) ? Vec3::Zero() : rnd.in_ball(L.u_max);
  const int m = kBlockSizes[static_cast<size_t>(trial) % kBlockSizes.size()];
  d.p.resize(3, m);
  d.v.resize(3, m);
  for (int c = 0; c < m; ++c) {
    d.p.col(c) = p0 + d.horizon * v0 + rnd.in_ball(0.3);
    d.v.col(c) = rnd.in_ball(L.v_max);
  }
  if (degenerate) {  // candidates exactly on an obstacle, on the reference, at rest
    d.p.col(0) = d.now.empty() ? d.ref_h.p : d.moved[0].p;
    d.v.col(0) = Vec3::Zero();
    if (m > 1) {
      d.p.col(1) = d.ref_h.p;
      d.v.col(1) = d.ref_h.v;
    }
  }
  const int n = kOtherSizes[static_cast<size_t>(trial) % kOtherSizes.size()];
  const Vec3 q0 = d.neighbours.empty() ? Vec3(p0 + rnd.at_distance(0.05, 0.9)) : d.neighbours[0].p;
  d.pb.resize(3, n);
  d.vb.resize(3, n);
  for (int c = 0; c < n; ++c) {
    d.pb.col(c) = q0 + rnd.in_ball(0.3);
    d.vb.col(c) = rnd.in_ball(L.v_max);
  }
  if (degenerate) d.pb.col(0) = d.p.col(0);
}

}  // namespace

Findings energy_finite(const Energy& e, const ContractOptions& o) {
  Findings f("energy.finite");
  RandomInputs rnd(o.seed);
  EnergyDraw d;
  for (int trial = 0; trial < o.trials; ++trial) {
    draw_energy(rnd, o.limits, trial, d);
    guarded(f, "add_heuristic (" + d.describe() + ")", [&] {
      HeuristicSum sum;
      e.add_heuristic(d.heuristic(), sum);
      f.expect(sum.total.allFinite() && sum.avoidance.allFinite(), [&] {
        return "add_heuristic gave total " + vec(sum.total) + ", avoidance " + vec(sum.avoidance) + " (" +
               d.describe() + ")";
      });
    });
    guarded(f, "add_unary (" + d.describe() + ")", [&] {
      Eigen::VectorXd out = Eigen::VectorXd::Zero(d.p.cols());
      e.add_unary(d.unary(), d.p, d.v, out);
      Eigen::Index bad = -1;
      for (Eigen::Index m = 0; m < out.size() && bad < 0; ++m)
        if (!std::isfinite(out(m))) bad = m;
      f.expect(bad < 0, [&] {
        return "add_unary gave " + num(out(bad)) + " for candidate " + std::to_string(bad) + " (p " +
               vec(d.p.col(bad)) + ", v " + vec(d.v.col(bad)) + "; " + d.describe() + ")";
      });
    });
    if (!e.is_pairwise()) continue;
    guarded(f, "add_pairwise (" + d.describe() + ")", [&] {
      Eigen::MatrixXd out = Eigen::MatrixXd::Zero(d.p.cols(), d.pb.cols());
      e.add_pairwise(d.p, d.v, d.pb, d.vb, out);
      f.expect(out.allFinite(), [&] { return "add_pairwise gave a non-finite entry (" + d.describe() + ")"; });
    });
  }
  return f;
}

Findings energy_additive(const Energy& e, const ContractOptions& o) {
  Findings f("energy.additive");
  RandomInputs rnd(o.seed + 1);
  EnergyDraw d;
  constexpr double kGuard = 1234.5;
  for (int trial = 0; trial < o.trials; ++trial) {
    draw_energy(rnd, o.limits, trial, d);
    guarded(f, "add_heuristic (" + d.describe() + ")", [&] {
      HeuristicSum zero, sum;
      sum.total = rnd.in_ball(5.0);
      sum.avoidance = rnd.in_ball(5.0);
      const HeuristicSum base = sum;
      e.add_heuristic(d.heuristic(), zero);
      e.add_heuristic(d.heuristic(), sum);
      bool ok = true;
      for (int a = 0; a < 3; ++a)
        ok = ok && close_sum(sum.total[a], base.total[a], zero.total[a]) &&
             close_sum(sum.avoidance[a], base.avoidance[a], zero.avoidance[a]);
      f.expect(ok, [&] {
        return "add_heuristic does not add to the sum: from total " + vec(base.total) + " it gave " +
               vec(sum.total) + " (from zero: " + vec(zero.total) + "), avoidance " + vec(base.avoidance) +
               " -> " + vec(sum.avoidance) + " (from zero: " + vec(zero.avoidance) + "); " + d.describe();
      });
    });
    guarded(f, "add_unary (" + d.describe() + ")", [&] {
      const Eigen::Index m = d.p.cols();
      Eigen::VectorXd zero = Eigen::VectorXd::Zero(m);
      Eigen::VectorXd big = Eigen::VectorXd::Constant(m + 4, kGuard);
      for (Eigen::Index k = 0; k < m; ++k) big(2 + k) = rnd.uniform(-10.0, 10.0);
      const Eigen::VectorXd base = big;
      e.add_unary(d.unary(), d.p, d.v, zero);
      e.add_unary(d.unary(), d.p, d.v, big.segment(2, m));
      f.expect(big(0) == kGuard && big(1) == kGuard && big(m + 2) == kGuard && big(m + 3) == kGuard,
               [&] { return "add_unary wrote outside its block of the buffer (" + d.describe() + ")"; });
      Eigen::Index bad = -1;
      for (Eigen::Index k = 0; k < m && bad < 0; ++k)
        if (!close_sum(big(2 + k), base(2 + k), zero(k))) bad = k;
      f.expect(bad < 0, [&] {
        return "add_unary does not add: entry " + std::to_string(bad) + " was " + num(base(2 + bad)) +
               ", became " + num(big(2 + bad)) + ", and from zero it is " + num(zero(bad)) + " (" + d.describe() + ")";
      });
    });
    if (!e.is_pairwise()) continue;
    guarded(f, "add_pairwise (" + d.describe() + ")", [&] {
      const Eigen::Index m = d.p.cols(), n = d.pb.cols();
      Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(m, n);
      Eigen::MatrixXd big = Eigen::MatrixXd::Constant(m + 3, n + 2, kGuard);
      for (Eigen::Index c = 0; c < n; ++c)
        for (Eigen::Index r = 0; r < m; ++r) big(1 + r, 1 + c) = rnd.uniform(-10.0, 10.0);
      const Eigen::MatrixXd base = big;
      e.add_pairwise(d.p, d.v, d.pb, d.vb, zero);
      e.add_pairwise(d.p, d.v, d.pb, d.vb, big.block(1, 1, m, n));
      bool guards = true, adds = true;
      for (Eigen::Index c = 0; c < n + 2; ++c)
        for (Eigen::Index r = 0; r < m + 3; ++r) {
          const bool in_block = r >= 1 && r <= m && c >= 1 && c <= n;
          if (!in_block) guards = guards && big(r, c) == kGuard;
          else adds = adds && close_sum(big(r, c), base(r, c), zero(r - 1, c - 1));
        }
      f.expect(guards, [&] { return "add_pairwise wrote outside its block of the matrix (" + d.describe() + ")"; });
      f.expect(adds, [&] { return "add_pairwise does not add into the matrix (" + d.describe() + ")"; });
    });
  }
  return f;
}

// One energy call on `a` twice and on `b` once, from the same zeroed buffer of `size` doubles:
// `call(e, buffer)` evaluates it. Reports where the three results differ in a bit.
template <class Buffer, class Call>
void three_times_alike(Findings& f, const Energy& a, const Energy& b, Buffer zero, const std::string& what,
                       const Call& call) {
  Buffer r1 = zero, r2 = zero, r3 = zero;
  call(a, r1);
  call(a, r2);
  call(b, r3);
  const auto n = static_cast<size_t>(r1.size());
  f.expect(same_bits(r1.data(), r2.data(), n), [&] { return what + " called twice on one object gave different values"; });
  f.expect(same_bits(r1.data(), r3.data(), n),
           [&] { return what + " on two objects built from the same entry gave different values"; });
}

Findings energy_deterministic(const Energy& a, const Energy& b, const ContractOptions& o) {
  Findings f("energy.deterministic");
  RandomInputs rnd(o.seed + 3);
  EnergyDraw d;
  for (int trial = 0; trial < o.trials; ++trial) {
    draw_energy(rnd, o.limits, trial, d);
    guarded(f, "add_heuristic (" + d.describe() + ")", [&] {
      three_times_alike(f, a, b, Eigen::Matrix<double, 6, 1>::Zero().eval(), "add_heuristic (" + d.describe() + ")",
                        [&](const Energy& e, Eigen::Matrix<double, 6, 1>& r) {
                          HeuristicSum sum;
                          e.add_heuristic(d.heuristic(), sum);
                          r << sum.total, sum.avoidance;
                        });
    });
    guarded(f, "add_unary (" + d.describe() + ")", [&] {
      three_times_alike(f, a, b, Eigen::VectorXd::Zero(d.p.cols()).eval(), "add_unary (" + d.describe() + ")",
                        [&](const Energy& e, Eigen::VectorXd& r) { e.add_unary(d.unary(), d.p, d.v, r); });
    });
    if (!a.is_pairwise()) continue;
    guarded(f, "add_pairwise (" + d.describe() + ")", [&] {
      three_times_alike(f, a, b, Eigen::MatrixXd::Zero(d.p.cols(), d.pb.cols()).eval(),
                        "add_pairwise (" + d.describe() + ")",
                        [&](const Energy& e, Eigen::MatrixXd& r) { e.add_pairwise(d.p, d.v, d.pb, d.vb, r); });
    });
  }
  return f;
}

Findings energy_gradient(const Energy& e, const ContractOptions& o) {
  Findings f("energy.gradient");
  if (!e.heuristic_is_gradient()) {
    f.skipped = "the energy does not declare heuristic_is_gradient()";
    return f;
  }
  const Limits& L = o.limits;
  RandomInputs rnd(o.seed + 2);
  constexpr double h = 1e-6;
  for (int trial = 0; trial < o.trials; ++trial) {
    const Vec3 V = rnd.in_ball(L.v_max);  // every velocity: damping terms vanish
    const Vec3 p0 = Vec3(4.0, 0.0, 1.5) + rnd.in_ball(1.0);
    std::vector<BetaPoint> obst;
    const int n_obst = rnd.integer(0, 4);
    for (int k = 0; k < n_obst; ++k) {
      BetaPoint b = rnd.chance(0.6) ? static_point(p0 + rnd.at_distance(0.03, 0.6), k)
                                    : sphere(p0 + rnd.at_distance(0.15, 0.8), rnd.uniform(0.05, 0.2), V, k);
      b.v = V;
      obst.push_back(b);
    }
    std::vector<RobotState> nbs;
    const int n_nb = rnd.integer(0, 4);
    for (int k = 0; k < n_nb; ++k) nbs.push_back(RobotState{p0 + rnd.at_distance(0.05, 0.9), V});
    const ReferenceSample ref{p0 + rnd.in_ball(2.0), V};
    const Agent self = agent(0, p0, V, obst);
    std::ostringstream where;
    where << "trial " << trial << ": p " << vec(p0) << ", v " << vec(V) << ", " << obst.size() << " obstacle(s), "
          << nbs.size() << " neighbour(s), reference p " << vec(ref.p);
    guarded(f, "the gradient check (" + where.str() + ")", [&] {
      HeuristicSum sum;
      e.add_heuristic(HeuristicInput{self, nbs, ref, L}, sum);
      Eigen::Matrix3Xd P(3, 6), Vm(3, 6);
      for (int a = 0; a < 3; ++a) {
        P.col(2 * a) = p0 + h * Vec3::Unit(a);
        P.col(2 * a + 1) = p0 - h * Vec3::Unit(a);
      }
      for (int c = 0; c < 6; ++c) Vm.col(c) = V;
      Eigen::VectorXd U = Eigen::VectorXd::Zero(6);
      e.add_unary(UnaryInput{self, obst, ref, 0.15, Vec3::Zero(), Vec3::Zero(), L}, P, Vm, U);
      if (e.is_pairwise()) {
        for (const RobotState& nb : nbs) {
          Eigen::Matrix3Xd pb = nb.p, vb = nb.v;
          Eigen::MatrixXd out = Eigen::MatrixXd::Zero(6, 1);
          e.add_pairwise(P, Vm, pb, vb, out);
          U += out.col(0);
        }
      }
      Vec3 grad;
      for (int a = 0; a < 3; ++a) grad[a] = (U(2 * a) - U(2 * a + 1)) / (2.0 * h);
      const double err = (sum.total + grad).norm();
      const double tol = 1e-5 * (1.0 + grad.norm()) + 1e-8 * (1.0 + U.cwiseAbs().maxCoeff());
      f.expect(std::isfinite(err) && err <= tol, [&] {
        return "add_heuristic total " + vec(sum.total) + " is not minus the finite-difference gradient " +
               vec(grad) + " (|difference| " + num(err) + " > " + num(tol) + "; " + where.str() + ")";
      });
    });
  }
  return f;
}

}  // namespace gibbsflock::testing
