#pragma once
// The tube fixture, eqs. (19)-(21): free motion inside a tube of radius r
// about a polyline axis, a c_tau fixture outside, and a switching band of
// depth epsilon inside the wall where outward motion (e . f < 0) meets the
// shaped admittance of eq. (19).
#include "vf/closest_point.hpp"
#include "vf/admittance.hpp"
#include "vf/guidance.hpp"
#include "vf/transition.hpp"

namespace vf {

struct TubeConfig {
  Real radius_m = 0.0017F;     // r
  Real epsilon_m = 0.000425F;  // the switching band, 0 < epsilon <= r
  int n = 1;                   // shape exponent of eq. (19), 1..kMaxShapeExponent
  // With c_tau = 0: apply the hard-wall rule outside (docs/fixture-format.md,
  // "Hard walls"); false gives eq. (6) literally.
  bool hard_wall = true;
};

// Eqs. (19)-(21) at the closest point `cp` (from a ClosestPointTracker):
// e = p(s_hat) - x_a, c_tu from eq. (19), delta_tu from eqs. (20)-(21).
// `c_tau` is the admittance outside. Mode::Tube; Mode::Degenerate when `cp`
// is not valid. Outside a hard tube (c_tau = 0) hard_wall_outward = -e/|e|.
Guidance tube_guidance(const TubeConfig& tube, const ClosestPoint& cp, const Vec3& x_a,
                       const Vec3& f, Real k_d, Real c_tau);

}  // namespace vf
