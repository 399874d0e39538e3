// What the contract checks share (testing/src/contracts_*.cpp): formatting of
// numbers for the findings, bitwise comparison and the guard that turns a
// plugin's throw into a failed check. Internal to the kit, not installed.
#pragma once
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "gibbsflock/testing/contracts.hpp"

namespace gibbsflock::testing::internal {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Every digit of a double (and of a vector): a finding names the exact value (contracts.cpp).
std::string num(double x);
std::string vec(const Vec3& v);

inline bool same_bits(const double* a, const double* b, size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }
inline bool same_bits(const Vec3& a, const Vec3& b) { return same_bits(a.data(), b.data(), 3); }

// |a - b| small against the magnitudes involved (a few roundings of one addition).
inline bool close_sum(double got, double base, double added) {
  return std::abs(got - (base + added)) <= 1e-12 * (1.0 + std::abs(base) + std::abs(added));
}

// Runs fn; a throw becomes a failed check naming what was being done.
template <class Fn>
void guarded(Findings& f, const std::string& doing, Fn&& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    const std::string what = e.what();
    f.expect(false, [&] { return doing + " threw: " + what; });
  } catch (...) {
    f.expect(false, [&] { return doing + " threw a non-standard exception"; });
  }
}

}  // namespace gibbsflock::testing::internal
