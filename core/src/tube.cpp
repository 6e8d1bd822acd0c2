#include "vf/tube.hpp"

#include <cmath>

namespace vf {

Guidance tube_guidance(const TubeConfig& tube, const ClosestPoint& cp, const Vec3& x_a,
                       const Vec3& f, Real k_d, Real c_tau) {
  Guidance g;
  g.c_tau = c_tau;
  g.mode = Mode::Tube;
  if (!cp.valid) {
    g.mode = Mode::Degenerate;
    return g;
  }
  const Vec3 e = cp.point - x_a;  // eq. (12): toward the axis
  const Real e_norm = std::sqrt(e.squaredNorm());
  const Real r = tube.radius_m;
  Vec3 e_t = Vec3::Zero();
  if (e_norm > r) {
    g.c_tau = c_tau;                     // eq. (19), outside
    e_t = (e / e_norm) * (e_norm - r);   // eq. (21)
    if (tube.hard_wall && !(c_tau > Real(0))) g.hard_wall_outward = -e / e_norm;
  } else if (e_norm > r - tube.epsilon_m && e.dot(f) < Real(0)) {
    g.c_tau = shaped_gain(c_tau, r - e_norm, tube.epsilon_m, tube.n);  // eq. (19), band, outward
  } else {
    g.c_tau = 1;                         // eq. (19), otherwise
  }
  g.error = e;
  g.delta = signum(f.dot(cp.tangent)) * cp.tangent + k_d * e_t;  // eq. (20)
  return g;
}

}  // namespace vf
