#include "vf/transition.hpp"

namespace vf {

Real integer_power(Real x, int n) {
  if (n < 1) n = 1;
  if (n > kMaxShapeExponent) n = kMaxShapeExponent;
  Real r = x;
  // bound: kMaxShapeExponent (n is clamped above)
  for (int i = 1; i < n; ++i) r *= x;
  return r;
}

Real shaped_gain(Real c_tau, Real depth_m, Real epsilon_m, int n) {
  Real ratio = depth_m / epsilon_m;
  if (!(ratio > Real(0))) ratio = 0;  // also catches NaN
  if (ratio > Real(1)) ratio = 1;
  return c_tau - integer_power(ratio, n) * (c_tau - Real(1));  // eqs. (19), (28)
}

}  // namespace vf
