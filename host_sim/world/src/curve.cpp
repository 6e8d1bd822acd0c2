#include "vfsim/world/curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vfsim::world {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Curve::Curve(std::vector<Vec2d> vertices) {
  std::vector<Vec3d> v;
  v.reserve(vertices.size());
  for (const Vec2d& p : vertices) v.emplace_back(p.x(), p.y(), 0.0);
  *this = spatial(std::move(v));
}

Curve Curve::spatial(std::vector<Vec3d> vertices) {
  Curve c;
  // Drop repeated vertices: a zero-length segment has no tangent.
  for (const Vec3d& v : vertices) {
    if (!c.vertices3_.empty() && (v - c.vertices3_.back()).norm() <= 1e-12) continue;
    c.vertices3_.push_back(v);
    c.vertices_.push_back(v.head<2>());
    if (v.z() != 0) c.planar_ = false;
  }
  c.s_.resize(c.vertices3_.size(), 0.0);
  for (std::size_t i = 1; i < c.vertices3_.size(); ++i)
    c.s_[i] = c.s_[i - 1] + (c.vertices3_[i] - c.vertices3_[i - 1]).norm();
  return c;
}

Curve Curve::sine(double amplitude_m, double wavelength_m, double x_start_m, double x_end_m,
                  double y0_m, double x0_m, double step_m) {
  if (!(wavelength_m > 0) || !(step_m > 0)) throw std::invalid_argument("sine: wavelength and step must be > 0");
  const double span = x_end_m - x_start_m;
  const auto n = static_cast<std::size_t>(std::ceil(std::fabs(span) / step_m));
  std::vector<Vec2d> v;
  v.reserve(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    const double x = x_start_m + span * static_cast<double>(i) / static_cast<double>(std::max<std::size_t>(n, 1));
    v.emplace_back(x, y0_m + amplitude_m * std::sin(2.0 * kPi * (x - x0_m) / wavelength_m));
  }
  return Curve(std::move(v));
}

Curve Curve::line(const Vec2d& a, const Vec2d& b) { return Curve(std::vector<Vec2d>{a, b}); }
Curve Curve::line(const Vec3d& a, const Vec3d& b) { return spatial({a, b}); }

Curve Curve::helix(double radius_m, double pitch_m, double turns, const Vec2d& center_xy_m, double z_start_m,
                   double phase_rad, double step_m) {
  if (!(radius_m > 0) || !(step_m > 0) || turns == 0)
    throw std::invalid_argument("helix: radius and step must be > 0 and turns non-zero");
  const double sweep_rad = 2.0 * kPi * turns;
  const double rise_m = pitch_m * std::fabs(turns);
  const double length_m = std::hypot(radius_m * sweep_rad, rise_m);
  const auto n = std::max<std::size_t>(static_cast<std::size_t>(std::ceil(length_m / step_m)), 1);
  std::vector<Vec3d> v;
  v.reserve(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    const double u = static_cast<double>(i) / static_cast<double>(n);
    const double a = phase_rad + sweep_rad * u;
    v.emplace_back(center_xy_m.x() + radius_m * std::cos(a), center_xy_m.y() + radius_m * std::sin(a),
                   z_start_m + rise_m * u);
  }
  return spatial(std::move(v));
}

std::size_t Curve::segment_at(double s_m) const {
  if (s_.size() < 2) return 0;
  auto it = std::upper_bound(s_.begin(), s_.end(), s_m);
  std::size_t i = it == s_.begin() ? 0 : static_cast<std::size_t>(it - s_.begin()) - 1;
  return std::min(i, s_.size() - 2);
}

Vec2d Curve::point_at(double s_m) const { return point3_at(s_m).head<2>(); }

Vec2d Curve::tangent_at(double s_m) const {
  if (vertices_.size() < 2) return Vec2d::UnitX();
  const std::size_t i = segment_at(std::clamp(s_m, 0.0, length_m()));
  return (vertices_[i + 1] - vertices_[i]).normalized();
}

Vec3d Curve::point3_at(double s_m) const {
  if (vertices3_.empty()) return Vec3d::Zero();
  if (vertices3_.size() == 1) return vertices3_[0];
  const double s = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s);
  const double len = s_[i + 1] - s_[i];
  const double u = len > 0 ? (s - s_[i]) / len : 0;
  return vertices3_[i] + u * (vertices3_[i + 1] - vertices3_[i]);
}

Vec3d Curve::tangent3_at(double s_m) const {
  if (vertices3_.size() < 2) return Vec3d::UnitX();
  const std::size_t i = segment_at(std::clamp(s_m, 0.0, length_m()));
  return (vertices3_[i + 1] - vertices3_[i]).normalized();
}

double Curve::curvature_at(double s_m, double half_window_m) const {
  if (vertices_.size() < 3 || !(half_window_m > 0)) return 0;
  const Vec2d a = tangent_at(s_m - half_window_m);
  const Vec2d b = tangent_at(s_m + half_window_m);
  const double turn = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  return std::fabs(turn) / (2 * half_window_m);
}

CurvePoint Curve::on_segment(std::size_t i, const Vec3d& x) const {
  const Vec3d a = vertices3_[i];
  const Vec3d d = vertices3_[i + 1] - a;
  const double len2 = d.squaredNorm();
  const double u = std::clamp((x - a).dot(d) / len2, 0.0, 1.0);
  CurvePoint cp;
  cp.point3 = a + u * d;
  cp.tangent3 = d / std::sqrt(len2);
  cp.point = cp.point3.head<2>();
  cp.tangent = cp.tangent3.head<2>();
  cp.s_m = s_[i] + u * (s_[i + 1] - s_[i]);
  const Vec3d r = x - cp.point3;
  cp.distance_m = r.norm();
  const double side = cp.tangent.x() * r.y() - cp.tangent.y() * r.x();
  cp.signed_offset_m = side >= 0 ? cp.distance_m : -cp.distance_m;
  cp.segment = i;
  return cp;
}

CurvePoint Curve::closest3(const Vec3d& x) const {
  CurvePoint best;
  if (vertices3_.size() < 2) return best;
  best.distance_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < vertices3_.size(); ++i) {
    const CurvePoint cp = on_segment(i, x);
    if (cp.distance_m < best.distance_m) best = cp;
  }
  return best;
}

double Curve::distance2(std::size_t i, const Vec3d& x) const {
  const Vec3d a = vertices3_[i];
  const Vec3d d = vertices3_[i + 1] - a;
  const double u = std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (x - a - u * d).squaredNorm();
}

CurvePoint Curve::closest3_near(const Vec3d& x, std::size_t hint_segment) const {
  if (vertices3_.size() < 2) return CurvePoint{};
  const std::size_t last = vertices3_.size() - 2;
  std::size_t lo = std::min(hint_segment, last);
  std::size_t hi = lo;
  std::size_t best_i = lo;
  double best = distance2(lo, x);
  // Widen the window one segment at a time on the side that improves; the
  // distance along a smooth curve is unimodal near the tracked point.
  for (;;) {
    bool improved = false;
    if (lo > 0) {
      const double d2 = distance2(lo - 1, x);
      if (d2 <= best) { best = d2; best_i = --lo; improved = true; }
    }
    if (hi < last) {
      const double d2 = distance2(hi + 1, x);
      if (d2 < best) { best = d2; best_i = ++hi; improved = true; }
    }
    if (!improved) break;
  }
  return on_segment(best_i, x);
}

Curve Curve::slice(double s_from_m, double s_to_m) const {
  std::vector<Vec3d> v;
  v.push_back(point3_at(s_from_m));
  for (std::size_t i = 0; i < vertices3_.size(); ++i)
    if (s_[i] > s_from_m && s_[i] < s_to_m) v.push_back(vertices3_[i]);
  v.push_back(point3_at(s_to_m));
  return spatial(std::move(v));
}

Curve join(const std::vector<Curve>& parts) {
  std::vector<Vec3d> v;
  for (const Curve& c : parts) v.insert(v.end(), c.vertices3().begin(), c.vertices3().end());
  return Curve::spatial(std::move(v));
}

Curve detour_around(const Curve& path, const Circle& circle, double clearance_m,
                    double* leave_s_m, double* rejoin_s_m) {
  const double r = circle.radius_m + clearance_m;
  // First and last vertex inside the enlarged circle.
  double s_in = -1, s_out = -1;
  double s_acc = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (i > 0) s_acc += (path.vertices()[i] - path.vertices()[i - 1]).norm();
    if ((path.vertices()[i] - circle.center).norm() < r) {
      if (s_in < 0) s_in = s_acc;
      s_out = s_acc;
    }
  }
  if (s_in < 0) return path;
  if (leave_s_m != nullptr) *leave_s_m = s_in;
  if (rejoin_s_m != nullptr) *rejoin_s_m = s_out;
  const Vec2d p_in = path.point_at(s_in);
  const Vec2d p_out = path.point_at(s_out);
  const double a_in = std::atan2(p_in.y() - circle.center.y(), p_in.x() - circle.center.x());
  double a_out = std::atan2(p_out.y() - circle.center.y(), p_out.x() - circle.center.x());
  // Of the two arcs from p_in to p_out, take the one whose midpoint lies to
  // the right of the direction of travel (Table III: "on the right half").
  const Vec2d travel = (p_out - p_in).norm() > 1e-12 ? Vec2d((p_out - p_in).normalized()) : path.tangent_at(s_in);
  double cw = a_in - a_out;  // clockwise sweep, in (0, 2 pi)
  while (cw <= 0) cw += 2 * kPi;
  while (cw > 2 * kPi) cw -= 2 * kPi;
  const double mid_cw = a_in - cw / 2;
  const Vec2d m_cw = circle.center + r * Vec2d(std::cos(mid_cw), std::sin(mid_cw)) - p_in;
  const bool cw_is_right = (travel.x() * m_cw.y() - travel.y() * m_cw.x()) < 0;
  const double sweep = cw_is_right ? -cw : (2 * kPi - cw);
  a_out = a_in + sweep;
  std::vector<Vec2d> arc;
  const auto n = static_cast<std::size_t>(std::ceil(std::fabs(sweep) * r / 2e-4)) + 2;
  for (std::size_t i = 0; i <= n; ++i) {
    const double a = a_in + sweep * static_cast<double>(i) / static_cast<double>(n);
    arc.push_back(circle.center + r * Vec2d(std::cos(a), std::sin(a)));
  }
  return join({path.slice(0, s_in), Curve(std::move(arc)), path.slice(s_out, path.length_m())});
}

}  // namespace vfsim::world
