#pragma once
// Ground-truth geometry of the world: the printed path (or hair) on the task
// plane, as a dense polyline in double precision with arc length. The world
// uses it to know the true tool error and to draw what the camera sees; the
// controller never reads it (it sees the path only through the tracker).
#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace vfsim::world {

using Vec2d = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;

struct CurvePoint {
  Vec2d point = Vec2d::Zero();
  Vec2d tangent = Vec2d::UnitX();  // unit, along increasing arc length
  double s_m = 0;                  // arc length of the point
  double distance_m = 0;           // from the query point
  double signed_offset_m = 0;      // query point relative to the curve, + to the left of the tangent
  std::size_t segment = 0;
};

class Curve {
 public:
  Curve() = default;
  explicit Curve(std::vector<Vec2d> vertices);

  // y = y0 + amplitude sin(2 pi (x - x0) / wavelength) from x_start to x_end
  // (either direction), sampled every `step_m` of x.
  static Curve sine(double amplitude_m, double wavelength_m, double x_start_m, double x_end_m,
                    double y0_m = 0, double x0_m = 0, double step_m = 1e-4);
  static Curve line(const Vec2d& a, const Vec2d& b);

  bool empty() const { return vertices_.size() < 2; }
  std::size_t size() const { return vertices_.size(); }
  const std::vector<Vec2d>& vertices() const { return vertices_; }
  double length_m() const { return s_.empty() ? 0 : s_.back(); }
  Vec2d point_at(double s_m) const;
  Vec2d tangent_at(double s_m) const;
  // Curvature (1/m) at s, from the turn of the tangent over +-half_window_m.
  double curvature_at(double s_m, double half_window_m) const;

  // Exact closest point. With a hint (the previous answer's segment), a
  // window of segments around it is searched first and widened while the
  // answer sits on the window's edge, so tracking along a run costs O(1).
  CurvePoint closest(const Vec2d& x) const;
  CurvePoint closest_near(const Vec2d& x, std::size_t hint_segment) const;

  // The sub-curve between two arc lengths (a < b).
  Curve slice(double s_from_m, double s_to_m) const;

 private:
  CurvePoint on_segment(std::size_t i, const Vec2d& x) const;
  double distance2(std::size_t i, const Vec2d& x) const;
  std::size_t segment_at(double s_m) const;

  std::vector<Vec2d> vertices_;
  std::vector<double> s_;
};

// Concatenation of curves (the end of one should meet the start of the next).
Curve join(const std::vector<Curve>& parts);

// A circular obstacle of Table III.
struct Circle {
  Vec2d center = Vec2d::Zero();
  double radius_m = 0;
};

// The route a person takes to avoid `circle` while following `path`: the
// path up to the circle, around the circle on the right of the direction of
// travel at `clearance_m` outside it, and back onto the path after it.
// Returns the path unchanged if it does not cross the circle.
Curve detour_around(const Curve& path, const Circle& circle, double clearance_m,
                    double* leave_s_m = nullptr, double* rejoin_s_m = nullptr);

}  // namespace vfsim::world
