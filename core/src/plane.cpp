#include "vf/plane.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace vf {

Vec3 any_orthogonal_unit(const Vec3& u) {
  Vec3 axis = Vec3::Zero();
  const Vec3 m = u.cwiseAbs();
  if (m.x() <= m.y() && m.x() <= m.z()) {
    axis.x() = 1;
  } else if (m.y() <= m.z()) {
    axis.y() = 1;
  } else {
    axis.z() = 1;
  }
  return unit_or_zero(axis - u * u.dot(axis));
}

PlaneGeometry make_plane(const PlaneConfig& config) {
  PlaneGeometry p;
  const Vec3 normal = unit_or_zero(config.normal);
  if (normal.isZero() || !is_finite(config.point)) return p;
  p.point = config.point;
  p.normal = normal;
  p.u1 = any_orthogonal_unit(normal);
  p.u2 = normal.cross(p.u1);
  p.valid = true;
  return p;
}

Guidance plane_guidance(const PlaneGeometry& plane, const Vec3& x_a, const Vec3& f, Real k_d,
                        Real c_tau) {
  Guidance g;
  g.n = 2;
  g.c_tau = c_tau;
  g.mode = Mode::Plane;
  if (!plane.valid) {
    g.mode = Mode::Degenerate;
    return g;
  }
  const Vec3& nu = plane.normal;
  g.error = nu * nu.dot(plane.point - x_a);  // analogue of eq. (12)
  const Vec3 f_in_plane = f - nu * nu.dot(f);
  const Vec3 u_f = unit_or_zero(f_in_plane);
  const Vec3 across = u_f.isZero() ? plane.u2 : Vec3(nu.cross(u_f));
  g.plane.col(0) = signum(f.dot(u_f)) * u_f + k_d * g.error;  // (P1), as eq. (13)
  g.plane.col(1) = across;
  return g;
}

}  // namespace vf
