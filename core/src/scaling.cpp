#include "vf/scaling.hpp"

#include <cmath>

namespace vf {

Real velocity_gain(const Scaling& s, Real speed) {
  if (speed <= s.kappa) return s.s1;
  return s.s1 * (Real(1) + s.s2 * (speed - s.kappa));
}

ScaledVelocity scale_velocity(const Scaling& s, const Vec3& v0) {
  if (!is_finite(v0)) return {Vec3::Zero(), Real(0), true};
  const Real speed0 = std::sqrt(v0.squaredNorm());
  const Real k_f = velocity_gain(s, speed0);
  Vec3 v = k_f * v0;
  const Real speed = std::sqrt(v.squaredNorm());
  if (!is_finite(speed)) return {Vec3::Zero(), k_f, true};
  if (speed > s.v_max) {
    v *= s.v_max / speed;
    return {v, k_f, true};
  }
  return {v, k_f, false};
}

}  // namespace vf
