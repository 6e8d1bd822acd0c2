#pragma once
// Reference directions: what each fixture geometry prefers at the tool, before
// the admittance law turns it into a velocity.
#include "vf/closest_point.hpp"

namespace vf {

enum class Mode : std::uint8_t {
  Isotropic,   // no fixture: v = c f
  Target,      // eq. (7)
  Curve,       // eqs. (9)-(13)
  Degenerate,  // delta had no length: D = 0 (paper-notes)
  // Plane, tube, cone and positioning.
  Plane,             // n = 2 plane fixture
  Tube,              // eqs. (19)-(21)
  Cone,              // eqs. (22)-(30)
  FineFree,          // inside S(rho): direction frozen at entry, c_tau = 1
  FineHard,          // inside S(rho): direction frozen at entry, c_tau = 0
  SnapVelocity,      // inside S(rho): eq. (17)
  SnapAcceleration,  // inside S(rho): eq. (18)
  Reached,           // within the reached-target tolerance: v = 0
  Invalid,           // the configuration was rejected: v = 0
};

const char* mode_name(Mode m);

// The preferred direction(s) and the effective c_tau at one tick.
struct Guidance {
  Vec3 delta = Vec3::Zero();  // n = 1: the paper's delta (not normalised)
  Mat32 plane = Mat32::Zero();  // n = 2: columns span the preferred plane
  int n = 1;
  Real c_tau = 1;             // effective c_tau (c_tu, c_co, ... in later fixtures)
  Vec3 error = Vec3::Zero();  // e: from the tool toward the reference, m
  Mode mode = Mode::Isotropic;
  // Tube and cone only: the unit outward normal of the wall when the tool is
  // outside a hard (c_tau = 0) wall, else zero. apply_admittance then applies
  // the hard-wall rule (docs/fixture-format.md, "Hard walls").
  Vec3 hard_wall_outward = Vec3::Zero();
};

// Eq. (7): delta_t = x_t - x_a.
Guidance target_guidance(const Vec3& x_t, const Vec3& x_a, Real c_tau);

// Eqs. (12)-(13): e = p(s_hat) - x_a and
// delta_c = signum(f . delta_p) delta_p + k_d e.
Guidance curve_guidance(const ClosestPoint& cp, const Vec3& x_a, const Vec3& f, Real k_d,
                        Real c_tau);

}  // namespace vf
