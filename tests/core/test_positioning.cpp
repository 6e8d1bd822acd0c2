// Near a target (II-B2, III-A, III-E): the switching sphere S(rho), the four
// fine-positioning schemes in closed loop, the velocity reduction, the
// reached-target tolerance and the smoothing at the switch.
#include <Eigen/Geometry>

#include "vf/fixture.hpp"
#include "vf/positioning.hpp"

#include "support/allocation_counter.hpp"
#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using vf::Real;
using vf::Vec3;

namespace {

const Vec3 kTarget(-0.035F, 0, 0);
constexpr float kDt = 0.01F;  // the paper's 100 Hz

// The III-E setup: (0, 0) to (-35 mm, 0), S of 1 mm, 5 um tolerance, the
// speed reduced linearly to 0.1 mm/s within 10 mm, 10 mm/s saturation.
vf::FixtureConfig table6_config(vf::FineScheme scheme, Real c_tau) {
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Target;
  cfg.admittance = {0.005F, c_tau};
  cfg.scaling.v_max = 0.01F;
  cfg.target = kTarget;
  cfg.positioning.sphere_radius_m = 0.001F;
  cfg.positioning.scheme = scheme;
  cfg.positioning.slow_radius_m = 0.01F;
  cfg.positioning.slow_floor_mps = 0.0001F;
  cfg.positioning.tolerance_m = 5e-6F;
  return cfg;
}

struct Run {
  bool reached = false;
  int ticks_to_reach = -1;
  int switch_tick = -1;
  float final_error_m = 0;
  float max_jump_at_switch = 0;    // |v(k) - v(k-1)| at the switch tick
  float max_jump_before = 0;       // the largest tick-to-tick change in the 20 ticks before
};

// A simulated user who pushes toward the target with 2 N, plus a sideways
// wobble; the robot follows the command exactly (x += v T).
Run closed_loop(vf::VirtualFixture& fixture, int max_ticks, float wobble_n) {
  Run run;
  vf_test::Rng rng(41);
  Vec3 x = Vec3::Zero();
  Vec3 v_last = Vec3::Zero();
  for (int k = 0; k < max_ticks; ++k) {
    const Vec3 toward = vf::unit_or_zero(kTarget - x);
    const Vec3 f = 2.0F * toward + Vec3(0, wobble_n * rng.uniform(-1, 1), 0);
    const vf::FixtureOutput out = fixture.step({x, f});
    const bool fine = out.mode == vf::Mode::FineFree || out.mode == vf::Mode::FineHard ||
                      out.mode == vf::Mode::SnapVelocity || out.mode == vf::Mode::SnapAcceleration;
    const float jump = (out.v - v_last).norm();
    if (fine && run.switch_tick < 0) {
      run.switch_tick = k;
      run.max_jump_at_switch = jump;
    } else if (run.switch_tick < 0 && k > 0) {
      run.max_jump_before = jump;  // keeps the last one before the switch
    }
    if (out.reached) {
      run.reached = true;
      run.ticks_to_reach = k;
      break;
    }
    x += out.v * kDt;
    v_last = out.v;
  }
  run.final_error_m = (kTarget - x).norm();
  return run;
}

}  // namespace

TEST_GROUP(Positioning){};

TEST(Positioning, testThatEachSchemeReachesTargetWithin5umInClosedLoop) {
  for (vf::FineScheme scheme : {vf::FineScheme::Free, vf::FineScheme::Hard, vf::FineScheme::Velocity,
                                vf::FineScheme::Acceleration}) {
    vf::VirtualFixture fixture(table6_config(scheme, 1.0F), nullptr, nullptr);
    const Run run = closed_loop(fixture, 200000, 0.5F);
    CHECK_TRUE(run.switch_tick > 0);
    CHECK_TRUE(run.reached);
    CHECK_TRUE(run.final_error_m <= 5e-6F);
    // Reached holds still.
    const vf::FixtureOutput after = fixture.step({kTarget + Vec3(3e-6F, 0, 0), Vec3(5, 5, 0)});
    CHECK_TRUE(after.v.isZero());
    CHECK_TRUE(after.mode == vf::Mode::Reached);
  }
}

// The tolerance is a radius: a tool anywhere within it has reached the
// target, and one just outside has not.
TEST(Positioning, testThatTheWholeToleranceSphereCountsAsReached) {
  const Real tolerance = table6_config(vf::FineScheme::Hard, 1.0F).positioning.tolerance_m;
  for (const float fraction : {0.6F, 0.99F}) {
    vf::VirtualFixture fixture(table6_config(vf::FineScheme::Hard, 1.0F), nullptr, nullptr);
    const vf::FixtureOutput out = fixture.step({kTarget + Vec3(0, fraction * tolerance, 0), Vec3(1, 0, 0)});
    CHECK_TRUE(out.reached);
    CHECK_TRUE(out.mode == vf::Mode::Reached);
  }
  vf::VirtualFixture outside(table6_config(vf::FineScheme::Hard, 1.0F), nullptr, nullptr);
  CHECK_FALSE(outside.step({kTarget + Vec3(0, 1.01F * tolerance, 0), Vec3(1, 0, 0)}).reached);
}

TEST(Positioning, testThatAccelerationSchemeShowsNoVelocityJumpAtSwitch) {
  vf::FixtureConfig cfg = table6_config(vf::FineScheme::Acceleration, 1.0F);
  vf::VirtualFixture accel(cfg, nullptr, nullptr);
  const Run a = closed_loop(accel, 200000, 0.0F);
  cfg.positioning.scheme = vf::FineScheme::Velocity;
  cfg.positioning.smoothing_samples = 0;
  vf::VirtualFixture velocity(cfg, nullptr, nullptr);
  const Run v = closed_loop(velocity, 200000, 0.0F);
  CHECK_TRUE(a.reached && v.reached);
  // Eq. (17) jumps from about 1.1 mm/s to k_c rho = 5 mm/s at the switch;
  // eq. (18) changes the velocity by one a T, no more than the approach
  // itself changes per tick (the speed limit falls as the target nears).
  CHECK_TRUE(v.max_jump_at_switch > 0.003F);
  CHECK_TRUE(a.max_jump_at_switch <= 0.0003F);
  CHECK_TRUE(a.max_jump_at_switch < 0.1F * v.max_jump_at_switch);
}

TEST(Positioning, testThatSwitchSmoothingSpreadsTheVelocityJumpOverNSamples) {
  const std::uint16_t n = 5;
  vf::FixtureConfig cfg = table6_config(vf::FineScheme::Velocity, 1.0F);
  cfg.positioning.smoothing_samples = n;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  // Arrive at the sphere with a known velocity, then sit just inside it.
  const Vec3 outside = kTarget + Vec3(0.00101F, 0, 0);
  const Vec3 inside = kTarget + Vec3(0.00099F, 0, 0);
  const Vec3 v_before = fixture.step({outside, Vec3(-2, 0, 0)}).v;
  const Vec3 v_target = 5.0F * (kTarget - inside);  // eq. (17), k_c = 5
  Vec3 last = v_before;
  for (int k = 1; k <= n + 1; ++k) {
    const Vec3 v = fixture.step({inside, Vec3(-2, 0, 0)}).v;
    const float w = 1.0F - static_cast<float>(k) / static_cast<float>(n + 1);
    CHECK_TRUE((v - (v_target + w * (v_before - v_target))).norm() < 1e-7F);
    CHECK_TRUE((v - last).norm() <= (v_target - v_before).norm() / static_cast<float>(n + 1) * 1.0001F);
    last = v;
  }
}

// The blend from the velocity before the switch answers the previous push.
// When the push reverses at the switch, free and hard must still not command
// against it (docs/fuzzing.md, "Passivity"); a push that keeps its direction
// gets the blend of II-B2 unchanged.
TEST(Positioning, testThatSwitchSmoothingNeverOpposesAReversedPushInFreeAndHard) {
  const std::uint16_t n = 5;
  for (const vf::FineScheme scheme : {vf::FineScheme::Free, vf::FineScheme::Hard}) {
    vf::FixtureConfig cfg = table6_config(scheme, 1.0F);
    cfg.positioning.smoothing_samples = n;
    cfg.positioning.slow_radius_m = 0;  // the blend alone, without the reduction
    vf::VirtualFixture fixture(cfg, nullptr, nullptr);
    const Vec3 outside = kTarget + Vec3(0.00101F, 0, 0);
    const Vec3 inside = kTarget + Vec3(0.00099F, 0, 0);
    const Vec3 v_before = fixture.step({outside, Vec3(-2, 0.5F, 0)}).v;
    CHECK_TRUE(v_before.x() < -0.005F);
    const Vec3 pull(2, -0.5F, 0.1F);  // reversed at the switch
    for (int k = 1; k <= n + 1; ++k) {
      const vf::FixtureOutput out = fixture.step({inside, pull});
      CHECK_TRUE(out.mode == vf::Mode::FineFree || out.mode == vf::Mode::FineHard);
      // Rounding is of the size of the terms: the velocity before the switch.
      CHECK_TRUE(out.v.dot(pull) >= -1e-5F * v_before.norm() * pull.norm());
    }
    // Same direction: the blend is v + w (v_before - v), as before.
    vf::VirtualFixture same(cfg, nullptr, nullptr);
    const Vec3 push(-2, 0.5F, 0);
    const Vec3 v0 = same.step({outside, push}).v;
    const vf::FixtureOutput first = same.step({inside, push});
    vf::FixtureConfig unsmoothed = cfg;
    unsmoothed.positioning.smoothing_samples = 0;
    vf::VirtualFixture plain(unsmoothed, nullptr, nullptr);
    (void)plain.step({outside, push});
    const Vec3 v_plain = plain.step({inside, push}).v;
    const float w = static_cast<float>(n) / static_cast<float>(n + 1);
    CHECK_TRUE((first.v - (v_plain + w * (v0 - v_plain))).norm() == 0.0F);
  }
}

TEST(Positioning, testThatMaximumSpeedFallsLinearlyToFloorNearTarget) {
  vf::PositioningConfig p;
  p.slow_radius_m = 0.01F;
  p.slow_floor_mps = 0.0001F;
  DOUBLES_EQUAL(0.01, static_cast<double>(vf::reduced_speed_limit(p, 0.01F, 0.02F)), 1e-9);
  DOUBLES_EQUAL(0.01, static_cast<double>(vf::reduced_speed_limit(p, 0.01F, 0.01F)), 1e-9);
  DOUBLES_EQUAL(0.00505, static_cast<double>(vf::reduced_speed_limit(p, 0.01F, 0.005F)), 1e-8);
  DOUBLES_EQUAL(0.0001, static_cast<double>(vf::reduced_speed_limit(p, 0.01F, 0.0F)), 1e-10);
  // In the fixture: the approach never exceeds the limit.
  vf::VirtualFixture fixture(table6_config(vf::FineScheme::Hard, 0.3F), nullptr, nullptr);
  for (int i = 0; i <= 100; ++i) {
    const float d = 0.0011F + 0.0002F * static_cast<float>(i);
    const vf::FixtureOutput out = fixture.step({kTarget + Vec3(d, 0, 0), Vec3(-10, 0, 0)});
    CHECK_TRUE(out.v.norm() <= vf::reduced_speed_limit(p, 0.01F, d) * 1.00001F);
    CHECK_TRUE(out.v.norm() >= vf::reduced_speed_limit(p, 0.01F, d) * 0.99999F);
  }
}

TEST(Positioning, testThatVelocityReductionIsOffInsideSphereForAutonomousSchemes) {
  vf::VirtualFixture snap(table6_config(vf::FineScheme::Velocity, 1.0F), nullptr, nullptr);
  vf::PositioningConfig p = table6_config(vf::FineScheme::Velocity, 1.0F).positioning;
  const Vec3 x = kTarget + Vec3(0.0009F, 0, 0);
  vf::FixtureOutput out;
  for (int k = 0; k < 10; ++k) out = snap.step({x, Vec3::Zero()});  // past the smoothing
  CHECK_TRUE(out.mode == vf::Mode::SnapVelocity);
  // k_c d = 4.5 mm/s, well above the 1 mm/s limit at 0.9 mm.
  DOUBLES_EQUAL(0.0045, static_cast<double>(out.v.norm()), 1e-7);
  CHECK_TRUE(out.v.norm() > 4 * vf::reduced_speed_limit(p, 0.01F, 0.0009F));
  // The hard scheme keeps the reduction.
  vf::VirtualFixture hard(table6_config(vf::FineScheme::Hard, 1.0F), nullptr, nullptr);
  for (int k = 0; k < 10; ++k) out = hard.step({x, Vec3(-10, 0, 0)});
  CHECK_TRUE(out.mode == vf::Mode::FineHard);
  CHECK_TRUE(out.v.norm() <= vf::reduced_speed_limit(p, 0.01F, 0.0009F) * 1.00001F);
}

// docs/fixture-format.md, "The velocity reduction inside S": with the
// reduction on inside S, no push gets the hard fixture over the last 1 mm in
// under ln(10.9)/0.99 = 2.41 s, so Table VI's 0.72 s means it was off there.
TEST(Positioning, testThatHardSchemeNeedsOverTwoSecondsForLastMillimetreWithReductionOn) {
  vf::FixtureConfig cfg = table6_config(vf::FineScheme::Hard, 1.0F);
  cfg.positioning.smoothing_samples = 0;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  Vec3 x = kTarget + Vec3(0.001F, 0, 0);
  int ticks = 0;
  for (; ticks < 100000; ++ticks) {
    const vf::FixtureOutput out = fixture.step({x, Vec3(-10, 0, 0)});  // 10 N: far past any limit
    if (out.reached) break;
    x += out.v * kDt;
  }
  const double seconds = ticks * static_cast<double>(kDt);
  CHECK_TRUE(seconds >= 2.3);  // the integral, less the 5 um tolerance and the Euler step
  CHECK_TRUE(seconds < 2.6);
}

TEST(Positioning, testThatSlowInsideSphereFalseLeavesOnlyTheClampInsideSphere) {
  const Vec3 x = kTarget + Vec3(0.0009F, 0, 0);
  vf::PositioningConfig p = table6_config(vf::FineScheme::Hard, 1.0F).positioning;
  for (vf::FineScheme scheme : {vf::FineScheme::Hard, vf::FineScheme::Free}) {
    vf::FixtureConfig cfg = table6_config(scheme, 1.0F);
    cfg.positioning.slow_inside_sphere = false;
    vf::VirtualFixture fixture(cfg, nullptr, nullptr);
    vf::FixtureOutput out;
    for (int k = 0; k < 10; ++k) out = fixture.step({x, Vec3(-10, 0, 0)});  // past the smoothing
    CHECK_TRUE(out.mode == (scheme == vf::FineScheme::Hard ? vf::Mode::FineHard : vf::Mode::FineFree));
    // 10 N at c = 0.005 asks for 50 mm/s: v_max (10 mm/s) clamps, not the 1 mm/s reduction.
    DOUBLES_EQUAL(0.01, static_cast<double>(out.v.norm()), 1e-7);
    CHECK_TRUE(out.v.norm() > 5 * vf::reduced_speed_limit(p, 0.01F, 0.0009F));
  }
  // Outside S the reduction still applies.
  vf::FixtureConfig cfg = table6_config(vf::FineScheme::Hard, 1.0F);
  cfg.positioning.slow_inside_sphere = false;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  const vf::FixtureOutput out = fixture.step({kTarget + Vec3(0.005F, 0, 0), Vec3(-10, 0, 0)});
  DOUBLES_EQUAL(static_cast<double>(vf::reduced_speed_limit(p, 0.01F, 0.005F)), static_cast<double>(out.v.norm()),
                1e-7);
}

TEST(Positioning, testThatHardSchemeMovesOnlyAlongDirectionFrozenAtEntry) {
  vf::FixtureConfig cfg = table6_config(vf::FineScheme::Hard, 0.6F);
  cfg.positioning.smoothing_samples = 0;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  const Vec3 entry = kTarget + Vec3(0.0006F, 0.0008F, 0);  // 1 mm off, in S
  (void)fixture.step({entry, Vec3(-1, 0, 0)});
  const Vec3 frozen = vf::unit_or_zero(kTarget - entry);
  vf_test::Rng rng(42);
  for (int i = 0; i < 200; ++i) {
    const Vec3 x = entry + rng.vec3(-1e-4F, 1e-4F);  // wherever the tool is now
    const Vec3 f = rng.vec3(-3, 3);
    const vf::FixtureOutput out = fixture.step({x, f});
    CHECK_TRUE(out.mode == vf::Mode::FineHard);
    CHECK_TRUE(out.v.cross(frozen).norm() <= 1e-6F * out.v.norm() + 1e-12F);
  }
}

TEST(Positioning, testThatFreeSchemeIsIsotropicInsideSphereAndReleasesOutside) {
  vf::FixtureConfig cfg = table6_config(vf::FineScheme::Free, 0.0F);  // hard outside
  cfg.positioning.smoothing_samples = 0;
  cfg.positioning.slow_radius_m = 0;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  const Vec3 inside = kTarget + Vec3(0.0005F, 0, 0);
  const vf::FixtureOutput out = fixture.step({inside, Vec3(0, 2, 0)});
  CHECK_TRUE(out.mode == vf::Mode::FineFree);
  CHECK_TRUE((out.v - 0.005F * Vec3(0, 2, 0)).norm() < 1e-9F);
  // Leaving S by more than the exit factor returns to the hard target fixture.
  const vf::FixtureOutput away = fixture.step({kTarget + Vec3(0.0016F, 0, 0), Vec3(0, 2, 0)});
  CHECK_TRUE(away.mode == vf::Mode::Target);
  CHECK_TRUE(away.v.norm() < 1e-9F);
}

TEST(Positioning, testThatTargetWithoutPositioningIsBitForBitTheOldLaw) {
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Target;
  cfg.admittance = {0.005F, 0.3F};
  cfg.scaling.s1 = 1;
  cfg.scaling.s2 = 50;
  cfg.scaling.kappa = 0.003F;
  cfg.scaling.v_max = 0.01F;
  cfg.target = kTarget;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  vf_test::Rng rng(43);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 x = rng.vec3(-0.05F, 0.05F);
    const Vec3 f = rng.vec3(-3, 3);
    const vf::FixtureOutput out = fixture.step({x, f});
    const vf::FixtureOutput ref =
        vf::apply_admittance(vf::target_guidance(cfg.target, x, 0.3F), cfg.admittance, cfg.scaling, f);
    CHECK_TRUE(out.v == ref.v);
    CHECK_TRUE(out.mode == ref.mode);
  }
}

TEST(Positioning, testThatPositioningTickDoesNotAllocate) {
  vf::VirtualFixture fixture(table6_config(vf::FineScheme::Acceleration, 1.0F), nullptr, nullptr);
  vf_test::AllocationCounter counter;
  const Run run = closed_loop(fixture, 200000, 0.5F);
  CHECK_EQUAL(0U, counter.count());
  CHECK_TRUE(run.reached);
}
