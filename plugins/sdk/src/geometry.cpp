#include "gibbsflock/geometry.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace gibbsflock {

namespace {
bool finite(const Vec3& v) { return v.allFinite(); }
}  // namespace

// ---------------------------------------------------------------- BoxShape

BoxShape::BoxShape(const Vec3& center, const Vec3& size, double yaw)
    : center_(center), size_(size), half_(0.5 * size), yaw_(yaw), cos_(std::cos(yaw)), sin_(std::sin(yaw)) {
  if (!finite(center) || !finite(size) || !std::isfinite(yaw))
    throw std::invalid_argument("BoxShape: non-finite center, size or yaw");
  if (!(size.minCoeff() > 0.0)) throw std::invalid_argument("BoxShape: every size must be > 0");
}

Vec3 BoxShape::to_local(const Vec3& p) const {
  const Vec3 d = p - center_;
  return Vec3(cos_ * d.x() + sin_ * d.y(), -sin_ * d.x() + cos_ * d.y(), d.z());
}

Vec3 BoxShape::to_world(const Vec3& q) const {
  return center_ + Vec3(cos_ * q.x() - sin_ * q.y(), sin_ * q.x() + cos_ * q.y(), q.z());
}

Vec3 BoxShape::closest_point(const Vec3& p) const {
  Vec3 q = to_local(p);
  bool inside = true;
  for (int k = 0; k < 3; ++k)
    if (std::abs(q[k]) > half_[k]) inside = false;
  if (!inside) {
    for (int k = 0; k < 3; ++k) q[k] = std::clamp(q[k], -half_[k], half_[k]);
    return to_world(q);
  }
  // Inside (or on the surface): project onto the nearest face; ties go to the lowest axis.
  int best = 0;
  double depth = half_[0] - std::abs(q[0]);
  for (int k = 1; k < 3; ++k) {
    const double d = half_[k] - std::abs(q[k]);
    if (d < depth) {
      depth = d;
      best = k;
    }
  }
  q[best] = q[best] >= 0.0 ? half_[best] : -half_[best];
  return to_world(q);
}

bool BoxShape::contains(const Vec3& p) const {
  const Vec3 q = to_local(p);
  return std::abs(q.x()) <= half_.x() && std::abs(q.y()) <= half_.y() && std::abs(q.z()) <= half_.z();
}

CollisionShape BoxShape::collision_shape() const {
  CollisionShape c;
  c.kind = CollisionShape::Kind::Box;
  c.size = size_;
  c.rotation = Eigen::AngleAxisd(yaw_, Vec3::UnitZ()).toRotationMatrix();
  c.translation = center_;
  return c;
}

std::string BoxShape::describe() const {
  return "{\"shape\":\"box\",\"center\":" + json_vector(center_) + ",\"size\":" + json_vector(size_) +
         ",\"yaw\":" + json_number(yaw_) + "}";
}

// ----------------------------------------------------------- CylinderShape

CylinderShape::CylinderShape(const Eigen::Vector2d& center_xy, double radius, double z_min, double z_max)
    : center_(center_xy), radius_(radius), z_min_(z_min), z_max_(z_max) {
  if (!center_xy.allFinite() || !std::isfinite(radius) || !std::isfinite(z_min) || !std::isfinite(z_max))
    throw std::invalid_argument("CylinderShape: non-finite parameter");
  if (!(radius > 0.0)) throw std::invalid_argument("CylinderShape: radius must be > 0");
  if (!(z_max > z_min)) throw std::invalid_argument("CylinderShape: z_max must be > z_min");
}

Vec3 CylinderShape::closest_point(const Vec3& p) const {
  const Eigen::Vector2d d = p.head<2>() - center_;
  const double r = d.norm();
  const bool radial_in = r <= radius_;
  const bool axial_in = p.z() >= z_min_ && p.z() <= z_max_;
  if (!(radial_in && axial_in)) {
    // Outside the solid: the closest point of the solid is on its surface.
    Eigen::Vector2d xy = radial_in ? p.head<2>().eval() : (center_ + d * (radius_ / r)).eval();
    return Vec3(xy.x(), xy.y(), std::clamp(p.z(), z_min_, z_max_));
  }
  // Inside: the nearest of the side, the top cap and the bottom cap (ties: side, top, bottom).
  const double to_side = radius_ - r;
  const double to_top = z_max_ - p.z();
  const double to_bottom = p.z() - z_min_;
  if (to_side <= to_top && to_side <= to_bottom) {
    const Eigen::Vector2d dir = r > 0.0 ? (d / r).eval() : Eigen::Vector2d::UnitX();
    const Eigen::Vector2d xy = center_ + radius_ * dir;
    return Vec3(xy.x(), xy.y(), p.z());
  }
  if (to_top <= to_bottom) return Vec3(p.x(), p.y(), z_max_);
  return Vec3(p.x(), p.y(), z_min_);
}

bool CylinderShape::contains(const Vec3& p) const {
  return (p.head<2>() - center_).norm() <= radius_ && p.z() >= z_min_ && p.z() <= z_max_;
}

CollisionShape CylinderShape::collision_shape() const {
  CollisionShape c;
  c.kind = CollisionShape::Kind::Cylinder;
  c.radius = radius_;
  c.length = z_max_ - z_min_;
  c.translation = Vec3(center_.x(), center_.y(), 0.5 * (z_min_ + z_max_));
  return c;
}

std::string CylinderShape::describe() const {
  return "{\"shape\":\"cylinder\",\"center\":" + json_vector(center_.data(), 2) + ",\"radius\":" +
         json_number(radius_) + ",\"z_min\":" + json_number(z_min_) + ",\"z_max\":" + json_number(z_max_) + "}";
}

// ---------------------------------------------------------------- helpers

std::shared_ptr<const StaticShape> make_box(const Vec3& center, const Vec3& size, double yaw) {
  return std::make_shared<const BoxShape>(center, size, yaw);
}

std::shared_ptr<const StaticShape> make_cylinder(const Eigen::Vector2d& center_xy, double radius, double z_min,
                                                 double z_max) {
  return std::make_shared<const CylinderShape>(center_xy, radius, z_min, z_max);
}

std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  if (x == 0.0) return "0";  // also for -0
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, res.ptr);
}

std::string json_vector(const double* data, int n) {
  std::string s = "[";
  for (int k = 0; k < n; ++k) {
    if (k) s += ",";
    s += json_number(data[k]);
  }
  return s + "]";
}

std::string describe_shapes(const std::vector<std::shared_ptr<const StaticShape>>& shapes) {
  std::string s = "[";
  for (size_t k = 0; k < shapes.size(); ++k) {
    if (k) s += ",";
    s += shapes[k]->describe();
  }
  return s + "]";
}

// ---------------------------------------------------------------- Polyline

Polyline::Polyline(std::vector<Vec3> points, bool closed) : points_(std::move(points)), closed_(closed) {
  for (const Vec3& v : points_)
    if (!finite(v)) throw std::invalid_argument("Polyline: non-finite point");
  if (closed_ && points_.size() > 1) points_.push_back(points_.front());
  cumulative_.reserve(points_.size());
  double s = 0.0;
  for (size_t k = 0; k < points_.size(); ++k) {
    if (k > 0) s += (points_[k] - points_[k - 1]).norm();
    cumulative_.push_back(s);
  }
}

PolylinePoint Polyline::at(double s) const {
  PolylinePoint out;
  if (points_.empty()) return out;
  const double len = length();
  if (points_.size() == 1 || !(len > 0.0)) {
    out.p = points_.front();
    return out;
  }
  if (closed_) {
    s = std::fmod(s, len);
    if (s < 0.0) s += len;
    if (s >= len) s = 0.0;  // fmod rounding
  } else {
    if (s <= 0.0) s = 0.0;
    if (s >= len) {
      out.p = points_.back();
      return out;
    }
  }
  // The segment k with cumulative_[k] <= s < cumulative_[k+1] (so zero-length ones are skipped).
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  size_t k = static_cast<size_t>(it - cumulative_.begin());
  k = std::clamp<size_t>(k, 1, cumulative_.size() - 1) - 1;
  const double seg = cumulative_[k + 1] - cumulative_[k];
  const Vec3 dir = (points_[k + 1] - points_[k]) / seg;
  out.p = points_[k] + (s - cumulative_[k]) * dir;
  out.tangent = dir.normalized();
  return out;
}

Vec3 polyline_point(const std::vector<Vec3>& points, double s, bool closed) {
  return Polyline(points, closed).at(s).p;
}

std::vector<Vec3> to_vec3_list(const std::vector<std::vector<double>>& points) {
  std::vector<Vec3> out;
  out.reserve(points.size());
  for (const auto& q : points) {
    if (q.size() != 3) throw std::invalid_argument("to_vec3_list: a point is not 3-dimensional");
    out.emplace_back(q[0], q[1], q[2]);
  }
  return out;
}

}  // namespace gibbsflock
