#pragma once
// What one control tick of any fixture takes and gives: FixtureInput in,
// FixtureOutput out, and the step shared by every guidance-based fixture:
// eq. (6), then the velocity scaling (31)-(32).
#include "vf/admittance.hpp"
#include "vf/guidance.hpp"
#include "vf/scaling.hpp"

namespace vf {

enum class FixtureKind : std::uint8_t {
  None,
  Target,  // eq. (7), with the optional switching sphere S(rho) of II-B2
  Curve,   // eqs. (9)-(13)
  Plane,   // n = 2 (docs/fixture-format.md, "plane")
  Tube,    // eqs. (19)-(21)
  Cone,    // eqs. (22)-(30)
  Task,    // a sequence of segments, II-B3 and II-C3
};

const char* fixture_kind_name(FixtureKind k);

struct ClosestPoint;

struct FixtureInput {
  Vec3 x_a = Vec3::Zero();  // tool tip position, base frame, m
  Vec3 f = Vec3::Zero();    // handle force, base frame, N
  // A reference measured from outside (the paper's vision mode, II-B1):
  // p(s_hat) and delta_p for the curve and tube fixtures, instead of the
  // path tracker's. Other kinds do not use it.
  const ClosestPoint* reference = nullptr;
  // The measured curvature there (1/m), for slowing before a bend
  // (vf/curvature_speed.hpp): a stored path's own is used otherwise.
  Real reference_curvature_per_m = 0;
};

struct FixtureOutput {
  Vec3 v = Vec3::Zero();            // commanded velocity, m/s (after scaling)
  Vec3 v_admittance = Vec3::Zero(); // eq. (6) before scaling, m/s (the autonomous
                                    // command itself in the snap-to schemes)
  Vec3 direction = Vec3::Zero();    // unit preferred direction (n = 1), or zero
  Real c_tau_eff = 1;
  Vec3 error = Vec3::Zero();        // e, m
  Real k_f = 1;
  bool clamped = false;             // v_max was hit (or a non-finite result zeroed)
  Mode mode = Mode::Isotropic;
  Real s_hat_m = 0;                 // curve fixtures: arc length of the closest point
  std::uint32_t segment = 0;
  // Fine positioning and tasks.
  bool reached = false;             // the target is reached: v = 0 (III-A, 5 um)
  std::uint8_t task_segment = 0;    // tasks: index of the active segment
  Real blend_weight = 0;            // tasks: weight of the previous segment's direction
};

// Eq. (6) then (31)-(32) applied to a guidance. Where the guidance marks a
// hard wall (Guidance::hard_wall_outward), the hard-wall rule of
// docs/fixture-format.md is applied to the eq. (6) velocity before scaling.
FixtureOutput apply_admittance(const Guidance& g, const Admittance& a, const Scaling& s,
                               const Vec3& f);
// The same, written into `out` in place (no FixtureOutput temporary to copy
// on the tick): the fields it gives (mode, error, c_tau_eff, direction,
// v_admittance, v, k_f, clamped); the others are left as they are.
void apply_admittance(const Guidance& g, const Admittance& a, const Scaling& s, const Vec3& f,
                      FixtureOutput& out);

}  // namespace vf
