// heuristic_cone: the candidates of the paper's eq. (19), biased by the
// heuristic control u_g: only directions within k_u * pi of u_g.
//
// frame: world     — the world (theta, phi) grid of `uniform` filtered to the
//                    cone (the paper's eq. (19); the count depends on where u_g
//                    points, because the grid clusters at the poles).
//        heuristic — the same grid built around +z, filtered to the cone around
//                    +z once, then rotated so that +z goes to u_g/|u_g|: the count
//                    does not depend on u_g's direction (its pole is u_g itself).
// exact_heuristic: true also offers the exact direction u_g/|u_g| (not in
// eq. (19): docs/deviations.md, "Readings"); false gives eq. (19)'s set, and a
// cone holding no grid direction is then an error.
// If |u_g| < 1e-9 the set is the uniform one. Magnitudes u_max/n_u, ..., u_max.
// Candidate order: magnitude outer (ascending); within a magnitude the exact
// u_g direction first (exact_heuristic), then the cone's grid directions in
// grid order (a grid direction equal to u_g's is not repeated); zero last if
// include_zero.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "gibbsflock/control_grid.hpp"
#include "gibbsflock/sampler.hpp"

namespace gibbsflock {

class HeuristicConeSampler final : public Sampler {
 public:
  static const ParamBindings<HeuristicConeSampler>& bindings() {
    static const ParamBindings<HeuristicConeSampler> b{
        fields_of(&HeuristicConeSampler::grid_),
        {ParamSpec::real("k_u", 0.2, "", 0.0, 1.0, "cone half-angle as a fraction of pi: keep angle(u, u_g) <= k_u*pi")
             .open_lower(),
         [](HeuristicConeSampler& s, double k_u) { s.half_angle_ = k_u * std::numbers::pi; }},
        {ParamSpec::choice("frame", "world", {"world", "heuristic"},
                           "grid frame: world (paper) or a grid whose pole is u_g (count independent of u_g)"),
         [](HeuristicConeSampler& s, const std::string& frame) { s.heuristic_frame_ = frame == "heuristic"; }},
        {ParamSpec::boolean("exact_heuristic", true,
                            "also offer the exact direction of u_g at every magnitude (not in the paper's eq. (19), "
                            "whose set is false)"),
         &HeuristicConeSampler::exact_heuristic_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext&) override {
    bindings().apply(p, *this);
    set_shortcuts();
    // Unit directions only: the magnitudes follow the u_max given to sample().
    dirs_ = grid_.directions();
    local_.clear();
    const Vec3 pole = Vec3::UnitZ();
    if (exact_heuristic_) local_.push_back(pole);
    for (const Vec3& d : dirs_)
      if (within(d, pole) && (!exact_heuristic_ || (d - pole).norm() >= kSame)) local_.push_back(d);
    if (heuristic_frame_ && local_.empty())
      p.fail("exact_heuristic", "no grid direction lies within k_u*pi of the cone's axis (k_u " +
                                    std::to_string(half_angle_ / std::numbers::pi) +
                                    "): raise k_u, refine the grid or set exact_heuristic: true");
    const int per_magnitude =
        heuristic_frame_ ? static_cast<int>(local_.size()) : static_cast<int>(dirs_.size()) + 1;
    capacity_ = std::max(per_magnitude, static_cast<int>(dirs_.size())) * grid_.n_u + (grid_.include_zero ? 1 : 0);
  }

  int capacity() const override { return capacity_; }

  int sample(const Vec3& u_g, double u_max, Eigen::Ref<Eigen::Matrix3Xd> out) const override {
    if (out.cols() < capacity_)
      throw std::length_error("heuristic_cone sampler: output buffer is smaller than capacity()");
    const double norm = u_g.norm();
    int nd = 0;  // directions per magnitude, written as unit vectors into columns [0, nd)
    if (!(norm >= kDegenerate)) {  // also catches NaN: fall back to the uniform set
      for (const Vec3& d : dirs_) out.col(nd++) = d;
    } else {
      const Vec3 axis = u_g / norm;
      if (heuristic_frame_) {
        const Eigen::Matrix3d r = frame_with_pole(axis);
        for (const Vec3& d : local_) out.col(nd++) = r * d;  // +z (local_[0] if exact) goes exactly to the axis
      } else {
        if (exact_heuristic_) out.col(nd++) = axis;
        for (const Vec3& d : dirs_)
          if (within(d, axis) && (!exact_heuristic_ || (d - axis).norm() >= kSame)) out.col(nd++) = d;
        if (nd == 0) throw std::runtime_error(empty_cone(axis));
      }
    }
    // Magnitudes: blocks k = n_u..2 from the unit block, then the unit block itself.
    const int n_u = grid_.n_u;
    for (int k = n_u; k >= 2; --k) out.middleCols((k - 1) * nd, nd) = (u_max * k / n_u) * out.leftCols(nd);
    out.leftCols(nd) *= u_max / n_u;
    int n = nd * n_u;
    if (grid_.include_zero) out.col(n++).setZero();
    return n;
  }

 private:
  static constexpr double kSame = 1e-9;        // two unit vectors closer than this are one direction
  static constexpr double kAngleTol = 1e-9;    // a direction on the cone's edge is inside
  static constexpr double kDegenerate = 1e-9;  // |u_g| below this: no cone axis
  static constexpr double kShortcut = 1e-6;    // rad: farther from the edge, the dot product decides

  std::string empty_cone(const Vec3& axis) const {
    return "heuristic_cone sampler: no grid direction lies within k_u*pi (k_u " +
           std::to_string(half_angle_ / std::numbers::pi) + ") of u_g's direction (" + std::to_string(axis.x()) +
           ", " + std::to_string(axis.y()) + ", " + std::to_string(axis.z()) +
           ") and exact_heuristic is false: raise k_u, refine the grid or set exact_heuristic: true";
  }

  // The angle test is atan2, accurate at the cone's edge. Directions more
  // than kShortcut rad from the edge are decided by the dot product alone
  // (the same answer: rounding moves a dot product by ~1e-16, not ~1e-7),
  // which spares the atan2 for all but the few grid directions near the edge.
  bool within(const Vec3& d, const Vec3& axis) const {
    const double c = d.dot(axis);
    if (c > cos_inside_) return true;
    if (c < cos_outside_) return false;
    return std::atan2(d.cross(axis).norm(), c) <= half_angle_ + kAngleTol;
  }
  void set_shortcuts() {
    cos_inside_ = half_angle_ - kShortcut > 0.0 ? std::cos(half_angle_ - kShortcut) : 2.0;
    cos_outside_ = half_angle_ + kShortcut < std::numbers::pi ? std::cos(half_angle_ + kShortcut) : -2.0;
  }

  // A rotation taking +z to `axis` (unit): columns x', y', axis with x' the
  // world x (or y, when x is nearly parallel to the axis) made orthogonal to
  // the axis. Exactly orthonormal for every axis; the identity for +z.
  static Eigen::Matrix3d frame_with_pole(const Vec3& axis) {
    const Vec3 a = std::abs(axis.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 x = (a - a.dot(axis) * axis).normalized();
    const Vec3 y = axis.cross(x);
    Eigen::Matrix3d r;
    r.col(0) = x;
    r.col(1) = y;
    r.col(2) = axis;
    return r;
  }

  std::vector<Vec3> dirs_;   // the world grid's distinct directions
  std::vector<Vec3> local_;  // heuristic frame: +z first (exact_heuristic), then the grid's directions in the cone
  ControlGrid grid_;
  bool heuristic_frame_ = false;
  bool exact_heuristic_ = true;
  double half_angle_ = 0.2 * std::numbers::pi;
  double cos_inside_ = 2.0, cos_outside_ = -2.0;  // dot products beyond which a direction is surely in / out
  int capacity_ = 0;
};

}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::HeuristicConeSampler, "heuristic_cone",
                  "candidates within k_u*pi of the heuristic control u_g (the paper's eq. (19))")
