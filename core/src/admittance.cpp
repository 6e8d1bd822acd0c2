#include "vf/admittance.hpp"

#include <cmath>

namespace vf {

Vec3 unit_or_zero(const Vec3& delta) {
  if (!is_finite(delta)) return Vec3::Zero();
  // Scale by the largest component first, so the squared norm neither
  // overflows for huge vectors nor underflows for tiny ones.
  const Real scale = delta.cwiseAbs().maxCoeff();
  if (!(scale > kDegenerateNorm)) return Vec3::Zero();
  const Vec3 scaled = delta / scale;
  return scaled / std::sqrt(scaled.squaredNorm());
}

Mat3 projector(const Vec3& delta) {
  const Vec3 u = unit_or_zero(delta);
  return u * u.transpose();
}

Mat3 projector(const Mat32& delta) {
  // Gram-Schmidt: the projector onto span(delta) is u1 u1' + u2 u2'.
  const Vec3 u1 = unit_or_zero(delta.col(0));
  const Vec3 second = delta.col(1);
  const Vec3 u2 = unit_or_zero(second - u1 * u1.dot(second));
  if (u1.isZero()) {
    return u2 * u2.transpose();
  }
  // When column 2 is (numerically) parallel to column 1, the rejection above is
  // rounding noise; only accept it if it is a real fraction of the column.
  const Real second_norm = unit_or_zero(second).isZero() ? Real(0) : second.cwiseAbs().maxCoeff();
  const Real rejection = (second - u1 * u1.dot(second)).cwiseAbs().maxCoeff();
  if (!(rejection > Real(1e-5) * second_norm)) return u1 * u1.transpose();
  return u1 * u1.transpose() + u2 * u2.transpose();
}

Vec3 admittance_velocity(const Admittance& a, const Mat3& D, const Vec3& f) {
  const Vec3 f_delta = D * f;         // eq. (4)
  const Vec3 f_tau = f - f_delta;
  return a.c * (f_delta + a.c_tau * f_tau);  // eq. (6)
}

Vec3 admittance_velocity_unit(const Admittance& a, const Vec3& u, const Vec3& f) {
  const Vec3 f_delta = u * u.dot(f);  // D f with D = u u'
  const Vec3 f_tau = f - f_delta;
  return a.c * (f_delta + a.c_tau * f_tau);
}

Vec3 admittance_velocity(const Admittance& a, const Vec3& delta, const Vec3& f) {
  return admittance_velocity_unit(a, unit_or_zero(delta), f);
}

}  // namespace vf
