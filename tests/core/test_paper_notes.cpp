// Every "Resolved" reading of ../shared/spec/paper-notes.md, pinned by a test
// named after it. Three are pinned where their code lives:
// - degenerate direction: test_admittance.cpp,
//   testThatResolvedDegenerateDirectionGivesZeroProjector and
//   testThatResolvedDegenerateTargetHoldsStillWhenHard (and, for the new
//   fixtures, testThatResolvedDegenerateDirectionInPlaneAndTubeGivesCCtauF
//   below);
// - closest point (footnote 1): test_closest_point.cpp,
//   testThatResolvedTrackerIsExactWheneverMinimiserIsUnique and
//   testThatResolvedClosestPointStaysContinuousAlongHairpin;
// - |v| of eq. (31) before scaling: test_admittance.cpp,
//   testThatResolvedScalingUsesUnscaledSpeed.
// The rest are here.
#include <Eigen/Geometry>

#include "vf/cone.hpp"
#include "vf/fixture.hpp"
#include "vf/positioning.hpp"

#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using vf::Real;
using vf::Vec3;

namespace {

const Vec3 kTarget(-0.035F, 0, 0);

vf::FixtureConfig positioning_config(vf::FineScheme scheme) {
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Target;
  cfg.admittance = {0.005F, 0.5F};
  cfg.target = kTarget;
  cfg.positioning.sphere_radius_m = 0.001F;
  cfg.positioning.scheme = scheme;
  cfg.positioning.smoothing_samples = 0;
  return cfg;
}

vf::ConeGeometry test_cone() {
  return vf::make_cone(Vec3(0.035F, 0, 0), kTarget, vf::tan_degrees(8.13F), 0.0005F, 1);
}

}  // namespace

TEST_GROUP(PaperNotes){};

// III-E prints "free motion (c_T = 0) and a hard virtual fixture (c_T = 1)";
// free motion is c_tau = 1 and hard is c_tau = 0.
TEST(PaperNotes, testThatResolvedFreeMotionIsCtauOneAndHardIsCtauZero) {
  const Vec3 x = kTarget + Vec3(0.0005F, 0, 0);
  const Vec3 f(1, 2, 0);
  vf::VirtualFixture free_scheme(positioning_config(vf::FineScheme::Free), nullptr, nullptr);
  const vf::FixtureOutput a = free_scheme.step({x, f});
  CHECK_TRUE(a.mode == vf::Mode::FineFree);
  DOUBLES_EQUAL(1.0, static_cast<double>(a.c_tau_eff), 0);
  CHECK_TRUE((a.v - 0.005F * f).norm() < 1e-9F);  // isotropic
  vf::VirtualFixture hard_scheme(positioning_config(vf::FineScheme::Hard), nullptr, nullptr);
  const vf::FixtureOutput b = hard_scheme.step({x, f});
  CHECK_TRUE(b.mode == vf::Mode::FineHard);
  DOUBLES_EQUAL(0.0, static_cast<double>(b.c_tau_eff), 0);
  CHECK_TRUE((b.v - Vec3(0.005F, 0, 0)).norm() < 1e-9F);  // only along the frozen -x line
}

// Eq. (18): when tau = (I - D) v_a vanishes (entry along delta, or at rest),
// the frame is completed with any unit vector orthogonal to delta. With equal
// gains on all three axes eq. (18) is frame-free only if R is orthonormal:
// a = k_v (R' v_r - v) + k_p (x_t - x_a).
TEST(PaperNotes, testThatResolvedVanishingTauCompletesFrameWithOrthogonalUnitVector) {
  const Real k_v = 20;
  const Real k_p = 30;
  const Real v_ref = 0.002F;
  const Real period = 0.01F;
  vf_test::Rng rng(51);
  for (int i = 0; i < 200; ++i) {
    vf::FixtureConfig cfg = positioning_config(vf::FineScheme::Acceleration);
    cfg.positioning.k_v = Vec3(k_v, k_v, k_v);
    cfg.positioning.k_p = Vec3(k_p, k_p, k_p);
    cfg.positioning.reference_speed_mps = v_ref;
    cfg.control_period_s = period;
    vf::VirtualFixture fixture(cfg, nullptr, nullptr);
    const Vec3 dir = vf::unit_or_zero(rng.vec3(-1, 1));
    const Vec3 outside = kTarget - 0.00102F * dir;
    const Vec3 entry = kTarget - 0.00099F * dir;
    // The approach hands over a velocity exactly along delta (or zero).
    const Vec3 f = (i % 2 == 0) ? Vec3(3.0F * dir) : Vec3(Vec3::Zero());
    const Vec3 v_a = fixture.step({outside, f}).v;
    const vf::FixtureOutput out = fixture.step({entry, Vec3::Zero()});
    CHECK_TRUE(out.mode == vf::Mode::SnapAcceleration);
    CHECK_TRUE(vf::is_finite(out.v));
    const Vec3 delta_t = kTarget - entry;
    const Vec3 u = vf::unit_or_zero(delta_t);
    const Real d_delta = u.dot(delta_t);
    const Vec3 v_r_world = u * (v_ref * (d_delta / delta_t.norm()));
    const Vec3 expected = v_a + period * (k_v * (v_r_world - v_a) + k_p * delta_t);
    CHECK_TRUE((out.v - expected).norm() <= 1e-6F * expected.norm() + 1e-9F);
  }
}

// "The command a is integrated to a velocity at the control rate": one tick
// changes v by a T, so halving T halves the change.
TEST(PaperNotes, testThatResolvedAccelerationCommandIsIntegratedAtControlPeriod) {
  Vec3 change[2];
  const Real periods[2] = {0.01F, 0.005F};
  for (int j = 0; j < 2; ++j) {
    vf::FixtureConfig cfg = positioning_config(vf::FineScheme::Acceleration);
    cfg.control_period_s = periods[j];
    vf::VirtualFixture fixture(cfg, nullptr, nullptr);
    const Vec3 v0 = fixture.step({kTarget + Vec3(0.0011F, 0.0001F, 0), Vec3(-2, 0, 0)}).v;
    const Vec3 v1 = fixture.step({kTarget + Vec3(0.0009F, 0.0001F, 0), Vec3::Zero()}).v;
    change[j] = v1 - v0;
  }
  CHECK_TRUE(change[0].norm() > 1e-6F);
  CHECK_TRUE((change[1] - 0.5F * change[0]).norm() <= 1e-4F * change[0].norm());
}

// Eq. (27)'s eta points inward, so outward is f . eta < 0 (the printed
// "f . eta >= 0" is backwards).
TEST(PaperNotes, testThatResolvedConeOutwardIsForceDotEtaNegative) {
  const vf::ConeGeometry cone = test_cone();
  const float along = 0.05F;
  const float wall = cone.tan_alpha * along;
  const Vec3 x = kTarget + Vec3(along, wall - 0.0002F, 0);  // in the band, +y side
  const vf::ConeState s = vf::cone_state(cone, x);
  const Vec3 eta = s.delta_t.cross(s.n_perp.cross(s.delta_t));
  CHECK_TRUE(eta.y() < 0);  // toward the axis: inward
  const Vec3 out_push(0, 2, 0);
  const Vec3 in_push(0, -2, 0);
  CHECK_TRUE(out_push.dot(eta) < 0);
  const vf::Guidance g_out = vf::cone_guidance(cone, s, out_push, 300, 0.0F);
  const vf::Guidance g_in = vf::cone_guidance(cone, s, in_push, 300, 0.0F);
  // Outward meets the shaped gain (0.4 for n = 1: 0.2 mm of 0.5 mm into the band).
  DOUBLES_EQUAL(0.4, static_cast<double>(g_out.c_tau), 2e-3);
  DOUBLES_EQUAL(1.0, static_cast<double>(g_in.c_tau), 0);
}

// Eq. (28) as the text explains it: outside -> c_tau; inside within epsilon
// of the wall and moving outward -> c~; otherwise (inside) -> 1.
TEST(PaperNotes, testThatResolvedConeGainIsCtauOutsideShapedInBandAndOneInside) {
  const vf::ConeGeometry cone = test_cone();
  const float along = 0.05F;
  const float wall = cone.tan_alpha * along;
  const Real c_tau = 0.3F;
  const Vec3 out_push(0, 2, 0);
  const auto gain = [&](float y, const Vec3& f) {
    const vf::ConeState s = vf::cone_state(cone, kTarget + Vec3(along, y, 0));
    return vf::cone_guidance(cone, s, f, 300, c_tau).c_tau;
  };
  DOUBLES_EQUAL(static_cast<double>(c_tau), static_cast<double>(gain(wall + 0.001F, out_push)), 0);   // outside
  DOUBLES_EQUAL(static_cast<double>(c_tau), static_cast<double>(gain(wall + 0.001F, -out_push)), 0);  // outside, inward
  const float depth = 0.00025F;
  const double shaped = 0.3 - (static_cast<double>(depth) / 0.0005) * (0.3 - 1);
  DOUBLES_EQUAL(shaped, static_cast<double>(gain(wall - depth, out_push)), 2e-3);  // band, outward
  DOUBLES_EQUAL(1.0, static_cast<double>(gain(wall - depth, -out_push)), 0);       // band, inward
  DOUBLES_EQUAL(1.0, static_cast<double>(gain(wall - 0.002F, out_push)), 0);       // deep inside
}

// The degenerate-direction rule in the new fixtures: a tube outside with
// k_d = 0 and a push across the axis has delta = 0, so v = c c_tau f; a push
// normal to a plane, on it, leaves D f = 0, so v = c c_tau f.
TEST(PaperNotes, testThatResolvedDegenerateDirectionInPlaneAndTubeGivesCCtauF) {
  vf::PathBuffer<2> path;
  (void)path.append(Vec3(-0.1F, 0, 0));
  (void)path.append(Vec3(0.1F, 0, 0));
  vf::ClosestPointTrackerBuffer<2> tracker;
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Tube;
  cfg.admittance = {0.005F, 0.4F};
  cfg.k_d = 0;
  cfg.tube = {0.001F, 0.00025F, 1};
  vf::VirtualFixture tube(cfg, &path, &tracker);
  const Vec3 f(0, 1, 2);
  const vf::FixtureOutput t = tube.step({Vec3(0, 0.003F, 0), f});
  CHECK_TRUE(t.mode == vf::Mode::Degenerate);
  CHECK_TRUE((t.v - 0.005F * 0.4F * f).norm() < 1e-9F);
  cfg.kind = vf::FixtureKind::Plane;
  cfg.plane = {Vec3::Zero(), Vec3(0, 0, 1)};
  cfg.k_d = 300;
  vf::VirtualFixture plane(cfg, nullptr, nullptr);
  const vf::FixtureOutput p = plane.step({Vec3(0.01F, 0.02F, 0), Vec3(0, 0, 3)});
  CHECK_TRUE((p.v - 0.005F * 0.4F * Vec3(0, 0, 3)).norm() < 1e-9F);
}
