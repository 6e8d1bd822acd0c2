#pragma once
// The plane fixture (n = 2): motion within a plane is preferred, and a
// correction tilts the preferred plane toward it, generalising eq. (13).
//
// With the unit normal nu, e = nu nu' (p0 - x_a) points from the tool toward
// the plane (the analogue of eq. (12)). Let u_f be the unit in-plane part of
// the force, (I - nu nu') f / |(I - nu nu') f|. The preferred subspace is
//   delta = [ signum(f . u_f) u_f + k_d e ,  nu x u_f ]                  (P1)
// i.e. eq. (13) applied along the in-plane push, plus the in-plane direction
// across the push, which is left untilted. Why this rule:
// - it is eq. (13) exactly in the slice spanned by the push and the normal:
//   for f in span(u_f, nu) it gives eq. (15) with y the distance to the plane;
// - it depends only on the plane, not on a choice of in-plane basis;
// - with e = 0 it spans the plane itself, and a hard plane (c_tau = 0) then
//   confines motion to the plane;
// - off the plane, pushing along the plane moves the tool back onto it, the
//   correction growing with k_d |e|, as for a curve.
// When the in-plane force vanishes, signum(f . u_f) = 0 as in eq. (13), u_f is
// taken as the configured basis vector u1, and delta = [k_d e, u2]; with e = 0
// too the first column vanishes and D projects onto u2, so v = c c_tau f
// (f is then normal to the plane): the degenerate-direction rule.
#include "vf/admittance.hpp"
#include "vf/guidance.hpp"

namespace vf {

struct PlaneConfig {
  Vec3 point = Vec3::Zero();    // p0, any point of the plane, m
  Vec3 normal = Vec3(0, 0, 1);  // need not be unit; must not vanish
};

// Computed once at configuration time.
struct PlaneGeometry {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3(0, 0, 1);  // unit
  Vec3 u1 = Vec3(1, 0, 0);      // unit, in the plane
  Vec3 u2 = Vec3(0, 1, 0);      // normal x u1
  bool valid = false;           // false when the normal vanishes or is not finite
};

PlaneGeometry make_plane(const PlaneConfig& config);

// Any unit vector orthogonal to the unit vector u (deterministic: built from
// the coordinate axis least aligned with u).
Vec3 any_orthogonal_unit(const Vec3& u);

// (P1). Mode::Plane, n = 2; error is e.
Guidance plane_guidance(const PlaneGeometry& plane, const Vec3& x_a, const Vec3& f, Real k_d,
                        Real c_tau);

}  // namespace vf
