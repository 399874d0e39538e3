// The samplers' contracts (contracts.hpp): within capacity, deterministic, within u_max.
#include <algorithm>
#include <bit>

#include "contract_support.hpp"

namespace gibbsflock::testing {

using namespace internal;

namespace {
Vec3 draw_u_g(RandomInputs& rnd, int trial, double u_max) {
  switch (trial % 6) {
    case 0: return Vec3::Zero();
    case 1: return u_max * rnd.unit();
    case 2: return 1e-13 * rnd.unit();
    case 3: return 50.0 * u_max * rnd.unit();
    default: return rnd.in_ball(3.0 * u_max);
  }
}
double draw_u_max(int trial, const Limits& L) {
  const double choices[] = {L.u_max, 0.05, 2.0};
  return choices[trial % 3];
}
constexpr double kSentinel = 1.2345678901234567e300;

// The trials' sample() inputs, drawn from seed o.seed + offset: fn(u_g, u_max, call) runs
// guarded, `call` naming the sample() call in the findings.
template <class Fn>
void each_sample_call(Findings& f, const ContractOptions& o, uint64_t offset, Fn&& fn) {
  RandomInputs rnd(o.seed + offset);
  for (int trial = 0; trial < o.trials; ++trial) {
    const double u_max = draw_u_max(trial, o.limits);
    const Vec3 u_g = draw_u_g(rnd, trial, u_max);
    const std::string call = "sample(u_g " + vec(u_g) + ", u_max " + num(u_max) + ")";
    guarded(f, call, [&] { fn(u_g, u_max, call); });
  }
}
}  // namespace

Findings sampler_capacity(const Sampler& s, const ContractOptions& o) {
  Findings f("sampler.capacity");
  int cap = 0;
  guarded(f, "capacity()", [&] { cap = s.capacity(); });
  f.expect(cap >= 1, [&] { return "capacity() is " + std::to_string(cap) + ": a sampler offers at least one candidate"; });
  if (cap < 1) return f;
  constexpr int kGuardCols = 2;
  each_sample_call(f, o, 3, [&](const Vec3& u_g, double u_max, const std::string& call) {
    Eigen::Matrix3Xd buf = Eigen::Matrix3Xd::Constant(3, cap + kGuardCols, kSentinel);
    const int n = s.sample(u_g, u_max, buf.leftCols(cap));
    f.expect(n >= 1 && n <= cap, [&] {
      return call + " returned " + std::to_string(n) + " candidates; capacity() is " + std::to_string(cap);
    });
    bool guards = true;
    for (int c = cap; c < cap + kGuardCols; ++c)
      for (int a = 0; a < 3; ++a) guards = guards && std::bit_cast<uint64_t>(buf(a, c)) == std::bit_cast<uint64_t>(kSentinel);
    f.expect(guards, [&] { return call + " wrote past capacity() = " + std::to_string(cap) + " columns"; });
  });
  return f;
}

Findings sampler_deterministic(const Sampler& a, const Sampler& b, const ContractOptions& o) {
  Findings f("sampler.deterministic");
  int cap = 0;
  guarded(f, "capacity()", [&] { cap = std::max(a.capacity(), b.capacity()); });
  if (cap < 1) return f;
  each_sample_call(f, o, 4, [&](const Vec3& u_g, double u_max, const std::string& call) {
    // Two spare columns each: a sampler that writes past its block must not corrupt the heap here.
    Eigen::Matrix3Xd x1 = Eigen::Matrix3Xd::Zero(3, cap + 2), x2 = x1, x3 = x1;
    const int n1 = std::clamp(a.sample(u_g, u_max, x1.leftCols(cap)), 0, cap);
    const int n2 = std::clamp(a.sample(u_g, u_max, x2.leftCols(cap)), 0, cap);
    const int n3 = std::clamp(b.sample(u_g, u_max, x3.leftCols(cap)), 0, cap);
    auto first_difference = [&](const Eigen::Matrix3Xd& y, int n) {
      for (int c = 0; c < n; ++c)
        if (!same_bits(x1.col(c).data(), y.col(c).data(), 3)) return c;
      return -1;
    };
    const int d2 = n1 == n2 ? first_difference(x2, n1) : 0;
    f.expect(n1 == n2 && d2 < 0, [&] {
      return call + " called twice on one object gave " + std::to_string(n1) + " then " + std::to_string(n2) +
             " candidates, first difference in column " + std::to_string(d2) + ": " + vec(x1.col(d2)) + " vs " +
             vec(x2.col(d2));
    });
    const int d3 = n1 == n3 ? first_difference(x3, n1) : 0;
    f.expect(n1 == n3 && d3 < 0, [&] {
      return call + " on two objects built from the same entry gave " + std::to_string(n1) + " and " +
             std::to_string(n3) + " candidates, first difference in column " + std::to_string(d3) + ": " +
             vec(x1.col(d3)) + " vs " + vec(x3.col(d3));
    });
  });
  return f;
}

Findings sampler_within_u_max(const Sampler& s, const ContractOptions& o) {
  Findings f("sampler.within_u_max");
  int cap = 0;
  guarded(f, "capacity()", [&] { cap = s.capacity(); });
  if (cap < 1) return f;
  each_sample_call(f, o, 5, [&](const Vec3& u_g, double u_max, const std::string& call) {
    Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, cap + 2);  // spare columns, as in sampler_deterministic
    const int n = std::clamp(s.sample(u_g, u_max, x.leftCols(cap)), 0, cap);
    for (int c = 0; c < n; ++c) {
      const Vec3 u = x.col(c);
      f.expect(u.allFinite() && u.norm() <= u_max * (1.0 + 1e-12), [&] {
        return call + ": candidate " + std::to_string(c) + " = " + vec(u) + " has |u| = " + num(u.norm()) + " > u_max";
      });
    }
  });
  return f;
}

}  // namespace gibbsflock::testing
