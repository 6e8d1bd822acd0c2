#include "vf/cone.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace vf {
namespace {

constexpr Real kPi = 3.14159265358979F;

// Taylor series to x^11 / x^12: for |x| <= pi/4 the truncation error is below
// 1e-9, far under float resolution.
Real sin_series(Real x) {
  const Real x2 = x * x;
  return x * (Real(1) - x2 / 6 * (Real(1) - x2 / 20 * (Real(1) - x2 / 42 * (Real(1) - x2 / 72 *
             (Real(1) - x2 / 110)))));
}

Real cos_series(Real x) {
  const Real x2 = x * x;
  return Real(1) - x2 / 2 * (Real(1) - x2 / 12 * (Real(1) - x2 / 30 * (Real(1) - x2 / 56 *
         (Real(1) - x2 / 90 * (Real(1) - x2 / 132)))));
}

}  // namespace

Real tan_degrees(Real deg) {
  if (!(deg >= Real(0)) || !(deg < Real(90))) return 0;
  constexpr Real kRadPerDeg = kPi / Real(180);
  if (deg <= Real(45)) {
    const Real x = deg * kRadPerDeg;
    return sin_series(x) / cos_series(x);
  }
  // tan(x) = cot(90 - x); 90 - deg is exact in float for deg in [45, 90].
  const Real y = (Real(90) - deg) * kRadPerDeg;
  return cos_series(y) / sin_series(y);
}

ConeGeometry make_cone(const Vec3& start, const Vec3& target, Real tan_alpha, Real epsilon_m,
                       int n, bool hard_wall) {
  ConeGeometry c;
  c.hard_wall = hard_wall;
  c.target = target;
  c.start = start;
  c.tan_alpha = tan_alpha;
  c.epsilon_m = epsilon_m;
  c.n = n;
  if (!is_finite(start) || !is_finite(target)) return c;
  const Vec3 axis = unit_or_zero(target - start);  // eq. (22)
  if (axis.isZero() || !(tan_alpha > Real(0)) || !is_finite(tan_alpha) ||
      !(epsilon_m > Real(0)) || !is_finite(epsilon_m))
    return c;
  c.axis = axis;
  // 1 / sin(alpha) = sqrt(1 + tan^2) / tan.
  c.tip_radius_m = epsilon_m * std::sqrt(Real(1) + tan_alpha * tan_alpha) / tan_alpha;
  c.valid = true;
  return c;
}

ConeGeometry make_cone(const ConeConfig& config, const Vec3& target) {
  return make_cone(config.start, target, tan_degrees(config.alpha_deg), config.epsilon_m, config.n,
                   config.hard_wall);
}

ConeState cone_state(const ConeGeometry& cone, const Vec3& x_a) {
  ConeState s;
  s.delta_t = cone.target - x_a;                  // eq. (7)
  const Real along = cone.axis.dot(s.delta_t);
  s.n_perp = s.delta_t - cone.axis * along;       // eq. (23): (I - a a')(x_t - x_a)
  s.n_perp_norm = std::sqrt(s.n_perp.squaredNorm());
  s.cone_m = cone.tan_alpha * std::fabs(along);   // eq. (25), |n_par| = |a . delta_t|
  s.inside = s.n_perp_norm <= s.cone_m;           // eq. (26)
  s.in_tip_region = s.inside && s.cone_m <= cone.epsilon_m;
  return s;
}

Guidance cone_guidance(const ConeGeometry& cone, const ConeState& state, const Vec3& f, Real k_d,
                       Real c_tau) {
  Guidance g;
  g.c_tau = c_tau;
  if (!cone.valid) {
    g.delta = state.delta_t;  // eq. (7)
    g.error = state.delta_t;
    g.mode = Mode::Target;
    return g;
  }
  g.mode = Mode::Cone;
  g.error = state.n_perp;
  const Vec3& delta_t = state.delta_t;
  const Vec3 eta = delta_t.cross(state.n_perp.cross(delta_t));  // eq. (27), points inward
  const bool outward = f.dot(eta) < Real(0);                     // paper-notes, Resolved
  Vec3 e_co = Vec3::Zero();
  if (!state.inside) {
    g.c_tau = c_tau;  // eq. (28), outside (paper-notes, Resolved)
    e_co = state.n_perp * ((state.n_perp_norm - state.cone_m) / state.n_perp_norm);  // eq. (30)
    if (cone.hard_wall && !(c_tau > Real(0))) {
      const Real along = cone.axis.dot(delta_t);
      // Gradient of |n_perp| - tan(alpha) |a . (x_t - x_a)| with respect to x_a.
      g.hard_wall_outward = unit_or_zero(-state.n_perp / state.n_perp_norm +
                                         cone.tan_alpha * signum(along) * cone.axis);
    }
  } else if (state.n_perp_norm > state.cone_m - cone.epsilon_m && outward) {
    g.c_tau = shaped_gain(c_tau, state.cone_m - state.n_perp_norm, cone.epsilon_m, cone.n);
  } else {
    g.c_tau = 1;
  }
  g.delta = signum(f.dot(delta_t)) * delta_t + k_d * e_co;  // eq. (29)
  return g;
}

}  // namespace vf
