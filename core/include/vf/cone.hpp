#pragma once
// The cone fixture, eqs. (22)-(30): a "virtual chamfer" funnelling the tool
// from a start point x_s to a target x_t. Readings (paper-notes, Resolved):
// eta of eq. (27) points inward, so motion is outward when f . eta < 0; and
// eq. (28) is: outside -> c_tau; inside within epsilon of the wall and moving
// outward -> c~; otherwise 1.
//
// Near the tip the whole cross-section lies in the band (cone(x_a) <= epsilon);
// entering that tip region switches to final positioning (II-C2, II-B2); see
// vf/positioning.hpp.
#include "vf/admittance.hpp"
#include "vf/guidance.hpp"
#include "vf/transition.hpp"

namespace vf {

struct ConeConfig {
  Vec3 start = Vec3::Zero();  // x_s, m
  Real alpha_deg = 8.13F;     // half-angle, in (0, 90) degrees
  Real epsilon_m = 0.0005F;   // the switching band, > 0
  int n = 1;                  // shape exponent of eq. (28), 1..kMaxShapeExponent
  // With c_tau = 0: the hard-wall rule outside (as TubeConfig::hard_wall).
  bool hard_wall = true;
  // Tasks only: build the cone from the tube segment before it (II-C3):
  // mu sin(alpha) = r, x_s = the path point of the last tool position before
  // the sphere was entered, and the tube's epsilon and n. alpha_deg, start,
  // epsilon_m and n above are then ignored.
  bool from_tube = false;
};

// Computed at configuration time (or, for a cone built from a tube, at the
// switch, with one square root): no transcendental function runs per tick.
struct ConeGeometry {
  Vec3 target = Vec3::Zero();  // x_t
  Vec3 start = Vec3::Zero();   // x_s
  Vec3 axis = Vec3(1, 0, 0);   // a, eq. (22)
  Real tan_alpha = 0;
  Real epsilon_m = 0;
  int n = 1;
  bool hard_wall = true;
  Real tip_radius_m = 0;       // epsilon / sin(alpha): the smallest sphere about
                               // x_t holding the tip region
  bool valid = false;          // false for x_s = x_t, or a bad alpha or epsilon
};

// tan of an angle in degrees, for 0 <= deg < 90, from a fixed polynomial in
// float: deterministic to the bit on every IEEE-754 FPU built with
// -ffp-contract=off (a C library's tanf may differ). Relative error < 1e-6.
Real tan_degrees(Real deg);

ConeGeometry make_cone(const Vec3& start, const Vec3& target, Real tan_alpha, Real epsilon_m,
                       int n, bool hard_wall = true);
ConeGeometry make_cone(const ConeConfig& config, const Vec3& target);

// The quantities of eqs. (23)-(26) at the tool.
struct ConeState {
  Vec3 delta_t = Vec3::Zero();  // x_t - x_a, eq. (7)
  Vec3 n_perp = Vec3::Zero();   // eq. (23), toward the axis
  Real n_perp_norm = 0;
  Real cone_m = 0;              // eq. (25)
  bool inside = false;          // eq. (26)
  bool in_tip_region = false;   // inside and cone(x_a) <= epsilon
};

ConeState cone_state(const ConeGeometry& cone, const Vec3& x_a);

// Eqs. (27)-(30). Mode::Cone; when the geometry is not valid, the reference
// target of eq. (7) with c_tau (Mode::Target). Outside a hard cone
// (c_tau = 0) hard_wall_outward is the unit outward normal of the wall.
Guidance cone_guidance(const ConeGeometry& cone, const ConeState& state, const Vec3& f, Real k_d,
                       Real c_tau);

}  // namespace vf
