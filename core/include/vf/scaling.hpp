#pragma once
// Velocity scaling, eq. (31), and the v_max clamp of eq. (32).
#include "vf/types.hpp"

namespace vf {

struct Scaling {
  Real s1 = 1.0F;
  Real s2 = 0.0F;            // s/m
  Real kappa = kInfinity;    // m/s
  Real v_max = kInfinity;    // m/s; infinity means no clamp
};

struct ScaledVelocity {
  Vec3 v;
  Real k_f;
  bool clamped;
};

// k_f of eq. (31); `speed` is |v| of the admittance output before scaling
// (paper-notes, Resolved).
Real velocity_gain(const Scaling& s, Real speed);

// Eq. (32): v = k_f(|v0|) v0, then the norm is clamped to v_max, keeping the
// direction. A non-finite v0 gives zero.
ScaledVelocity scale_velocity(const Scaling& s, const Vec3& v0);

}  // namespace vf
