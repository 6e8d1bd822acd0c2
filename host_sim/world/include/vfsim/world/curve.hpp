#pragma once
// Ground-truth geometry of the world: the printed path (or hair), as a dense
// polyline in double precision with arc length. The world uses it to know the
// true tool error and to draw what the camera sees; the controller never
// reads it (it sees the path only through the tracker).
//
// The curve is 3-D (a helix, 3-D points): vertices3, point3_at, tangent3_at,
// closest3. Its 2-D forms (vertices(), point_at, tangent_at, curvature_at,
// closest of a Vec2d) are the task
// plane's: the x, y projection, a query point taken at z = 0. They serve the
// planar world models (the camera, the human operator, the obstacle detour)
// and are exact for a planar curve (every z = 0), whose 3-D and 2-D answers
// are the same numbers.
#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace vfsim::world {

using Vec2d = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;

struct CurvePoint {
  Vec2d point = Vec2d::Zero();     // x, y of point3
  Vec2d tangent = Vec2d::UnitX();  // x, y of tangent3 (unit for a planar curve)
  Vec3d point3 = Vec3d::Zero();
  Vec3d tangent3 = Vec3d::UnitX(); // unit, along increasing arc length
  double s_m = 0;                  // arc length of the point
  double distance_m = 0;           // from the query point
  double signed_offset_m = 0;      // distance_m, + where the query is to the left of the tangent in x, y
  std::size_t segment = 0;
};

class Curve {
 public:
  Curve() = default;
  explicit Curve(std::vector<Vec2d> vertices);  // in the plane z = 0
  static Curve spatial(std::vector<Vec3d> vertices);

  // y = y0 + amplitude sin(2 pi (x - x0) / wavelength) from x_start to x_end
  // (either direction), sampled every `step_m` of x.
  static Curve sine(double amplitude_m, double wavelength_m, double x_start_m, double x_end_m,
                    double y0_m = 0, double x0_m = 0, double step_m = 1e-4);
  static Curve line(const Vec2d& a, const Vec2d& b);
  static Curve line(const Vec3d& a, const Vec3d& b);
  // A helix about the axis through center_xy_m along z: radius_m, rising
  // pitch_m per turn (negative: descending), `turns` turns (negative:
  // clockwise seen from +z), from the angle phase_rad at z_start_m; sampled
  // every `step_m` of arc length.
  static Curve helix(double radius_m, double pitch_m, double turns, const Vec2d& center_xy_m, double z_start_m,
                     double phase_rad, double step_m = 1e-4);

  bool empty() const { return vertices_.size() < 2; }
  std::size_t size() const { return vertices_.size(); }
  const std::vector<Vec2d>& vertices() const { return vertices_; }
  const std::vector<Vec3d>& vertices3() const { return vertices3_; }
  bool planar() const { return planar_; }  // every vertex at z = 0
  double length_m() const { return s_.empty() ? 0 : s_.back(); }
  Vec2d point_at(double s_m) const;
  Vec2d tangent_at(double s_m) const;
  Vec3d point3_at(double s_m) const;
  Vec3d tangent3_at(double s_m) const;
  // Curvature (1/m) at s, from the turn of the tangent over +-half_window_m.
  double curvature_at(double s_m, double half_window_m) const;

  // Exact closest point. With a hint (the previous answer's segment), a
  // window of segments around it is searched first and widened while the
  // answer sits on the window's edge, so tracking along a run costs O(1).
  CurvePoint closest3(const Vec3d& x) const;
  CurvePoint closest3_near(const Vec3d& x, std::size_t hint_segment) const;
  CurvePoint closest(const Vec2d& x) const { return closest3(Vec3d(x.x(), x.y(), 0.0)); }
  CurvePoint closest_near(const Vec2d& x, std::size_t hint_segment) const {
    return closest3_near(Vec3d(x.x(), x.y(), 0.0), hint_segment);
  }

  // The sub-curve between two arc lengths (a < b).
  Curve slice(double s_from_m, double s_to_m) const;

 private:
  CurvePoint on_segment(std::size_t i, const Vec3d& x) const;
  double distance2(std::size_t i, const Vec3d& x) const;
  std::size_t segment_at(double s_m) const;

  std::vector<Vec3d> vertices3_;
  std::vector<Vec2d> vertices_;  // x, y of vertices3_
  std::vector<double> s_;
  bool planar_ = true;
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
