// The vectorised kernel of inter_robot's pairwise matrices: a header of its
// own only so that tests/energies/test_inter_robot.cpp can check both builds
// of it (AVX2 and baseline) against each other bit for bit.
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>

namespace gibbsflock {
namespace inter_robot_kernel {

// cos(pi x) for 0 <= x <= 2, without branches. Folded to [0, 1] (cos(pi x)
// = cos(pi (2 - x))), then cos(pi x) = -sin(t) with t = pi (x - 1/2) in
// [-pi/2, pi/2], from sin's Taylor series to t^21: the next term is below
// 1.2e-18, so the result is within rounding (a few 1e-16) of the exact
// value, like libm's, but not bit-identical to it (InterRobot.CosPi*).
__attribute__((always_inline)) inline double cos_pi(double x) {
  const double f = std::min(x, 2.0 - x);
  const double t = std::numbers::pi * (f - 0.5);
  const double z = t * t;
  // sin t = t (1 - z q(z)), q(z) = 1/3! - z/5! + ... - z^9/21!, Horner in z.
  double q = -1.0 / 51090942171709440000.0;  // -1/21!
  q = q * z + 1.0 / 121645100408832000.0;     // 1/19!
  q = q * z - 1.0 / 355687428096000.0;        // -1/17!
  q = q * z + 1.0 / 1307674368000.0;          // 1/15!
  q = q * z - 1.0 / 6227020800.0;             // -1/13!
  q = q * z + 1.0 / 39916800.0;               // 1/11!
  q = q * z - 1.0 / 362880.0;                 // -1/9!
  q = q * z + 1.0 / 5040.0;                   // 1/7!
  q = q * z - 1.0 / 120.0;                    // -1/5!
  q = q * z + 1.0 / 6.0;                      // 1/3!
  return t * (z * q - 1.0);                   // -sin t
}

// The potential's constants, copied so that the compiler knows the stores
// into out change none of them.
struct Shape {
  double k_a, inv_r_f, d_t, slope, offset;
};

// psi at the k distances from (bx, by, bz) to (xa, ya, za)[0..k), into v: one
// branch-free loop that the compiler turns into SIMD code.
__attribute__((always_inline)) inline void psi_column_body(const Shape& s, const double* xa, const double* ya,
                                                           const double* za, double bx, double by, double bz, int k,
                                                           double* v) {
  const double k_a = s.k_a, inv_r_f = s.inv_r_f, d_t = s.d_t, slope = s.slope, offset = s.offset;
  for (int m = 0; m < k; ++m) {
    const double dx = xa[m] - bx, dy = ya[m] - by, dz = za[m] - bz;
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inner = k_a * (1.0 + cos_pi(std::min(d * inv_r_f, 2.0)));
    const double tail = slope * (d - d_t) + offset;
    v[m] = d <= d_t ? inner : tail;
  }
}

// The loop built twice, for AVX2 (4 doubles a step) and for the x86-64
// baseline (SSE2, 2), and picked once by the CPU the plugin runs on. Both do
// the same IEEE operations in the same order and neither fuses a multiply-add
// (-ffp-contract=off), so the results are identical on every machine, and no
// build needs -march=native. (Not target_clones: clang exports its resolver
// symbol, and a plugin exports only its manifest.)
using PsiColumn = void (*)(const Shape&, const double*, const double*, const double*, double, double, double, int,
                           double*);
__attribute__((target("avx2"))) inline void psi_column_avx2(const Shape& s, const double* xa, const double* ya,
                                                     const double* za, double bx, double by, double bz, int k,
                                                     double* v) {
  psi_column_body(s, xa, ya, za, bx, by, bz, k, v);
}
inline void psi_column_baseline(const Shape& s, const double* xa, const double* ya, const double* za, double bx, double by,
                         double bz, int k, double* v) {
  psi_column_body(s, xa, ya, za, bx, by, bz, k, v);
}
inline PsiColumn pick_psi_column() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") ? psi_column_avx2 : psi_column_baseline;
}

}  // namespace inter_robot_kernel
}  // namespace gibbsflock
