// Tasks (II-B3, II-C3): where the switch happens, the bounded direction
// blend, tubes then cone, eight segments, and C1 corner rounding.
#include <Eigen/Geometry>

#include "vf/corner_smoothing.hpp"
#include "vf/fixture.hpp"

#include "support/allocation_counter.hpp"
#include "support/random.hpp"
#include "support/sine_path.hpp"
#include "support/tube_then_cone.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>

using vf::Real;
using vf::Vec3;

namespace {

using vf_test::sine_path;

constexpr float kDt = 0.01F;

float angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

vf::FixtureConfig task_base() {
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Task;
  cfg.admittance = {0.005F, 1.0F};
  cfg.scaling.v_max = 0.01F;
  return cfg;
}

vf::TaskSegment target_segment(const Vec3& x_t, Real c_tau) {
  vf::TaskSegment seg;
  seg.kind = vf::FixtureKind::Target;
  seg.c_tau = c_tau;
  seg.target = x_t;
  seg.positioning.sphere_radius_m = 0.001F;
  seg.positioning.scheme = vf::FineScheme::Hard;
  seg.positioning.slow_radius_m = 0.01F;
  seg.positioning.tolerance_m = 5e-6F;
  seg.advance.kind = vf::AdvanceKind::Never;
  return seg;
}

// A user who pushes along the path (toward increasing s) while a path
// segment is active, toward the target afterwards.
Vec3 user_force(const vf::Path& path, const Vec3& x, const Vec3& x_t, bool on_path) {
  if (!on_path) return 2.0F * vf::unit_or_zero(x_t - x);
  const vf::ClosestPoint cp = vf::closest_point_global(path, x);
  return 2.0F * cp.tangent + 0.3F * (cp.point - x) / 0.001F;
}

struct PathThenTarget {
  int switch_tick = -1;
  bool switched_where_it_should = false;
  float max_step_rad = 0;     // the largest direction change per tick in the blend
  float allowed_step_rad = 0; // what the blend allows there
  float jump_at_switch_rad = 0;
  bool reached = false;
};

// II-B3 / III-G: follow the sine, switch at S(mu = 10 mm) about the crest
// (x_t on the path, where the path bends most), then position at x_t.
PathThenTarget run_path_then_target(std::uint16_t blend_samples) {
  vf::PathBuffer<257> path;
  sine_path(path, 257);
  vf::ClosestPointTrackerBuffer<257> tracker;
  const Vec3 x_t = path.point_at(path.length_m() * 0.25F);  // the crest
  vf::FixtureConfig cfg = task_base();
  cfg.task.count = 2;
  cfg.task.blend_samples = blend_samples;
  vf::TaskSegment& curve = cfg.task.segments[0];
  curve.kind = vf::FixtureKind::Curve;
  curve.c_tau = 0.6F;
  curve.k_d = 300;
  curve.advance.kind = vf::AdvanceKind::Sphere;
  curve.advance.center = x_t;
  curve.advance.radius_m = 0.01F;
  cfg.task.segments[1] = target_segment(x_t, 0.6F);
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  CHECK_TRUE(fixture.problem().ok());

  PathThenTarget r;
  Vec3 x = path.vertex(0);
  float previous_distance = (x_t - x).norm();
  Vec3 last_dir = Vec3::Zero();
  Vec3 last_old = Vec3::Zero();
  Vec3 last_new = Vec3::Zero();
  float theta = 0;
  const float n1 = static_cast<float>(blend_samples + 1);
  for (int k = 0; k < 20000; ++k) {
    const bool on_path = fixture.task().active() == 0;
    const Vec3 f = user_force(path, x, x_t, on_path);
    const vf::FixtureOutput out = fixture.step({x, f});
    const float distance = (x_t - x).norm();
    if (out.task_segment == 1 && r.switch_tick < 0) {
      r.switch_tick = k;
      r.switched_where_it_should = distance <= 0.01F && previous_distance > 0.01F;
      r.jump_at_switch_rad = angle_between(out.direction, last_dir);
      // The two directions being blended, evaluated independently.
      const Vec3 u_old = vf::unit_or_zero(
          vf::curve_guidance(vf::closest_point_global(path, x), x, f, 300, 0.6F).delta);
      const Vec3 u_new = vf::unit_or_zero(x_t - x);
      theta = angle_between(u_old.dot(u_new) < 0 ? Vec3(-u_old) : u_old, u_new);
      last_old = u_old;
      last_new = u_new;
    } else if (r.switch_tick >= 0 && k <= r.switch_tick + blend_samples + 1) {
      const Vec3 u_old = vf::unit_or_zero(
          vf::curve_guidance(vf::closest_point_global(path, x), x, f, 300, 0.6F).delta);
      const Vec3 u_new = vf::unit_or_zero(x_t - x);
      const float drift = std::fmax(angle_between(u_old, last_old), angle_between(u_new, last_new));
      // nlerp moves by at most 2 tan(theta/2) per unit of weight.
      const float allowed = 2.0F * std::tan(0.5F * theta) / n1 + drift + 1e-4F;
      const float step = angle_between(out.direction, last_dir);
      r.max_step_rad = std::fmax(r.max_step_rad, step);
      if (step > allowed) r.allowed_step_rad = allowed;  // remember a violation
      last_old = u_old;
      last_new = u_new;
    }
    if (out.reached) {
      r.reached = true;
      break;
    }
    if (r.switch_tick < 0) previous_distance = distance;
    last_dir = out.direction;
    x += out.v * kDt;
  }
  return r;
}

}  // namespace

TEST_GROUP(Task){};

TEST(Task, testThatPathThenTargetSwitchesAtTheSphereAboutTheTarget) {
  const PathThenTarget r = run_path_then_target(10);
  CHECK_TRUE(r.switch_tick > 0);
  CHECK_TRUE(r.switched_where_it_should);
  CHECK_TRUE(r.reached);
}

TEST(Task, testThatBlendedDirectionHasNoJumpLargerThanTheBlendAllows) {
  const PathThenTarget unblended = run_path_then_target(0);
  const PathThenTarget blended = run_path_then_target(10);
  // Without the blend the direction jumps by tens of degrees at the switch.
  CHECK_TRUE(unblended.jump_at_switch_rad > 0.3F);
  CHECK_TRUE(blended.max_step_rad > 0);
  CHECK_EQUAL(0.0F, blended.allowed_step_rad);  // no tick exceeded its allowance
  CHECK_TRUE(blended.jump_at_switch_rad < 0.25F * unblended.jump_at_switch_rad);
}

TEST(Task, testThatTubesThenConeBuildsTheConeFromTheTubeAtTheSwitch) {
  vf::PathBuffer<257> path;
  sine_path(path, 257);
  vf::ClosestPointTrackerBuffer<257> tracker;
  const Vec3 x_t = path.point_at(path.length_m() * 0.5F);  // (35 mm, 0), III-G
  const float r = 0.0017F;
  const float mu = 0.01F;
  vf::FixtureConfig cfg = task_base();
  cfg.task.count = 2;
  vf::TaskSegment& tube = cfg.task.segments[0];
  tube.kind = vf::FixtureKind::Tube;
  tube.c_tau = 0;
  tube.k_d = 300;
  tube.tube = {r, r / 4, 1};
  tube.advance.kind = vf::AdvanceKind::Sphere;
  tube.advance.center = x_t;
  tube.advance.radius_m = mu;
  vf::TaskSegment& cone = cfg.task.segments[1];
  cone.kind = vf::FixtureKind::Cone;
  cone.c_tau = 0;
  cone.k_d = 300;
  cone.target = x_t;
  cone.cone.from_tube = true;
  cone.positioning.tolerance_m = 5e-6F;
  cone.positioning.slow_radius_m = 0.01F;
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  CHECK_TRUE(fixture.problem().ok());

  Vec3 x = path.vertex(0) + Vec3(0, 0.0005F, 0);
  Vec3 x_before = x;
  bool checked_switch = false;
  bool reached = false;
  for (int k = 0; k < 40000 && !reached; ++k) {
    const bool on_path = fixture.task().active() == 0;
    const vf::FixtureOutput out = fixture.step({x, user_force(path, x, x_t, on_path)});
    if (out.task_segment == 1 && !checked_switch) {
      checked_switch = true;
      CHECK_TRUE((x_t - x).norm() <= mu);
      CHECK_TRUE((x_t - x_before).norm() > mu);
      const vf::ConeGeometry& geom = fixture.task().current().cone();
      CHECK_TRUE(geom.valid);
      // mu sin(alpha) = r
      const double tan_alpha = static_cast<double>(geom.tan_alpha);
      const double sin_alpha = tan_alpha / std::sqrt(1 + tan_alpha * tan_alpha);
      DOUBLES_EQUAL(static_cast<double>(r), static_cast<double>(mu) * sin_alpha, 1e-7);
      // x_s: the path point of the last tool position before the sphere.
      const Vec3 expected_start = vf::closest_point_global(path, x_before).point;
      CHECK_TRUE((geom.start - expected_start).norm() < 1e-7F);
      DOUBLES_EQUAL(static_cast<double>(r / 4), static_cast<double>(geom.epsilon_m), 1e-9);
    }
    reached = out.reached;
    x_before = x;
    x += out.v * kDt;
  }
  CHECK_TRUE(checked_switch);
  CHECK_TRUE(reached);
  CHECK_TRUE((x_t - x).norm() <= 5e-6F);
}

TEST(Task, testThatTaskRunsThroughEightSegmentsInOrder) {
  vf::PathBuffer<129> path;
  sine_path(path, 129);
  vf::ClosestPointTrackerBuffer<129> tracker;
  vf::FixtureConfig cfg = task_base();
  cfg.task.count = vf::kMaxTaskSegments;
  CHECK_TRUE(vf::kMaxTaskSegments >= 8);
  const std::size_t last = vf::kMaxTaskSegments - 1;
  for (std::size_t i = 0; i < last; ++i) {
    vf::TaskSegment& seg = cfg.task.segments[i];
    seg.kind = (i % 2 == 0) ? vf::FixtureKind::Curve : vf::FixtureKind::Tube;
    seg.c_tau = 0.3F;
    seg.k_d = 300;
    seg.advance.kind = vf::AdvanceKind::ArcLength;
    seg.advance.s_m = path.length_m() * 0.8F * static_cast<float>(i + 1) / static_cast<float>(last);
  }
  const Vec3 x_t = path.vertex(path.size() - 1);
  cfg.task.segments[last] = target_segment(x_t, 0.3F);
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  CHECK_TRUE(fixture.problem().ok());
  Vec3 x = path.vertex(0);
  std::size_t seen = 0;
  bool reached = false;
  for (int k = 0; k < 100000 && !reached; ++k) {
    const bool on_path = fixture.task().active() < last;
    const vf::FixtureOutput out = fixture.step({x, user_force(path, x, x_t, on_path)});
    CHECK_TRUE(out.task_segment == seen || out.task_segment == seen + 1);  // in order, one at a time
    seen = out.task_segment;
    reached = out.reached;
    x += out.v * kDt;
  }
  CHECK_EQUAL(last, seen);
  CHECK_TRUE(reached);
  CHECK_EQUAL(last, static_cast<std::size_t>(fixture.task().switches()));
}

TEST(Task, testThatConeFromTubeWithoutTubeBeforeItIsRejected) {
  vf::FixtureConfig cfg = task_base();
  cfg.task.count = 2;
  cfg.task.segments[0].kind = vf::FixtureKind::Curve;
  cfg.task.segments[0].advance.kind = vf::AdvanceKind::Sphere;
  cfg.task.segments[0].advance.radius_m = 0.01F;
  cfg.task.segments[1].kind = vf::FixtureKind::Cone;
  cfg.task.segments[1].cone.from_tube = true;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  CHECK_FALSE(fixture.problem().ok());
  STRCMP_EQUAL("from_tube", fixture.problem().key);
  CHECK_EQUAL(1, fixture.problem().segment);
  const vf::FixtureOutput out = fixture.step({Vec3::Zero(), Vec3(1, 0, 0)});
  CHECK_TRUE(out.v.isZero());
  CHECK_TRUE(out.mode == vf::Mode::Invalid);
  cfg.task.count = 0;
  vf::VirtualFixture empty(cfg, nullptr, nullptr);
  STRCMP_EQUAL("segment", empty.problem().key);
}

// A right-angle corner rounded with R = 2 mm: tangent points at R tan(45 deg)
// from the corner, arc vertices on the circle, and the tangent turns by a
// few degrees per vertex instead of 90 degrees at once.
TEST(Task, testThatRoundedCornerHasContinuousTangent) {
  vf::PathBuffer<8> corner;
  (void)corner.append(Vec3(0, 0, 0));
  (void)corner.append(Vec3(0.01F, 0, 0));
  (void)corner.append(Vec3(0.01F, 0.01F, 0));
  vf::PathBuffer<128> rounded;
  const vf::CornerRounding rounding{0.002F, 1e-6F};
  CHECK_TRUE(vf::round_corners(corner, rounding, rounded) == vf::RoundingResult::Ok);
  CHECK_TRUE(rounded.size() > 8);
  CHECK_TRUE((rounded.vertex(1) - Vec3(0.008F, 0, 0)).norm() < 1e-7F);
  CHECK_TRUE((rounded.vertex(rounded.size() - 2) - Vec3(0.01F, 0.002F, 0)).norm() < 1e-7F);
  const Vec3 centre(0.008F, 0.002F, 0);
  float max_turn = 0;
  for (std::size_t i = 1; i + 1 < rounded.size(); ++i) {
    CHECK_TRUE(std::fabs((rounded.vertex(i) - centre).norm() - 0.002F) < 1e-7F);
    const Vec3 a = rounded.vertex(i) - rounded.vertex(i - 1);
    const Vec3 b = rounded.vertex(i + 1) - rounded.vertex(i);
    max_turn = std::fmax(max_turn, angle_between(a, b));
  }
  // The chord tolerance bounds the turn: sagitta R (1 - cos(phi/2)) <= 1 um.
  const float allowed = 2.0F * std::acos(1.0F - 1e-6F / 0.002F);
  CHECK_TRUE(max_turn <= allowed * 1.01F + 1e-4F);
  CHECK_TRUE(max_turn < 0.1F);  // against 1.571 rad unrounded
  // The tangent a tracker reports along the path changes by no more than that.
  vf::ClosestPointTrackerBuffer<128> tracker;
  Vec3 last = Vec3::Zero();
  for (int k = 0; k <= 2000; ++k) {
    const Vec3 p = rounded.point_at(rounded.length_m() * static_cast<float>(k) / 2000.0F);
    const vf::ClosestPoint cp = tracker.update(rounded, p);
    if (k > 0) CHECK_TRUE(angle_between(cp.tangent, last) <= max_turn + 1e-5F);
    last = cp.tangent;
  }
}

TEST(Task, testThatShortSegmentsShrinkTheRadiusSoArcsNeverOverlap) {
  vf::PathBuffer<8> zigzag;
  (void)zigzag.append(Vec3(0, 0, 0));
  (void)zigzag.append(Vec3(0.001F, 0.001F, 0));
  (void)zigzag.append(Vec3(0.002F, 0, 0));
  (void)zigzag.append(Vec3(0.003F, 0.001F, 0.0005F));
  vf::PathBuffer<512> rounded;
  CHECK_TRUE(vf::round_corners(zigzag, {0.01F, 1e-6F}, rounded) == vf::RoundingResult::Ok);
  // The rounded path is shorter than the original and never turns back.
  CHECK_TRUE(rounded.length_m() < zigzag.length_m());
  for (std::size_t i = 1; i + 1 < rounded.size(); ++i) {
    const Vec3 a = rounded.vertex(i) - rounded.vertex(i - 1);
    const Vec3 b = rounded.vertex(i + 1) - rounded.vertex(i);
    CHECK_TRUE(a.dot(b) > 0);
  }
  vf::PathBuffer<4> tiny;
  CHECK_TRUE(vf::round_corners(zigzag, {0.01F, 1e-6F}, tiny) == vf::RoundingResult::Full);
  CHECK_TRUE(vf::round_corners(zigzag, {0.0F, 1e-6F}, rounded) == vf::RoundingResult::BadInput);
}

TEST(Task, testThatTaskTickDoesNotAllocate) {
  vf::PathBuffer<1024> path;
  sine_path(path, 1024);
  vf::ClosestPointTrackerBuffer<1024> tracker;
  vf::FixtureConfig cfg = task_base();
  cfg.task.count = 2;
  vf::TaskSegment& tube = cfg.task.segments[0];
  tube.kind = vf::FixtureKind::Tube;
  tube.c_tau = 0;
  tube.k_d = 300;
  const Vec3 x_t = path.point_at(path.length_m() * 0.5F);
  tube.advance = {vf::AdvanceKind::Sphere, x_t, 0.01F, 0};
  cfg.task.segments[1].kind = vf::FixtureKind::Cone;
  cfg.task.segments[1].target = x_t;
  cfg.task.segments[1].cone.from_tube = true;
  cfg.task.segments[1].positioning.tolerance_m = 5e-6F;
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  Vec3 x = path.vertex(0);
  vf_test::AllocationCounter counter;
  for (int k = 0; k < 20000; ++k) {
    const bool on_path = fixture.task().active() == 0;
    const Vec3 f = user_force(path, x, x_t, on_path);
    x += fixture.step({x, f}).v * kDt;
  }
  CHECK_EQUAL(0U, counter.count());
  CHECK_EQUAL(1U, fixture.task().switches());
}

// Bad input stays safe: non-finite or huge positions and forces never give
// a non-finite or over-fast command, for every new kind.
TEST(Task, testThatNoNewFixtureEmitsNonFiniteCommands) {
  vf::PathBuffer<65> path;
  sine_path(path, 65);
  vf::ClosestPointTrackerBuffer<65> tracker;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float specials[] = {0.0F, 1e-30F, 0.035F, -0.035F, 1e10F, -3e38F, nan, inf, -inf};
  vf::FixtureConfig configs[5];
  configs[0].kind = vf::FixtureKind::Plane;
  configs[1].kind = vf::FixtureKind::Tube;
  configs[2].kind = vf::FixtureKind::Cone;
  configs[2].target = Vec3(-0.035F, 0, 0);
  configs[2].cone.start = Vec3(0.035F, 0, 0);
  configs[3].kind = vf::FixtureKind::Target;
  configs[3].positioning = target_segment(Vec3::Zero(), 0).positioning;
  configs[3].positioning.scheme = vf::FineScheme::Acceleration;
  configs[4] = task_base();
  configs[4].task.count = 2;
  configs[4].task.segments[0].kind = vf::FixtureKind::Tube;
  configs[4].task.segments[0].advance = {vf::AdvanceKind::Sphere, Vec3::Zero(), 0.01F, 0};
  configs[4].task.segments[1].kind = vf::FixtureKind::Cone;
  configs[4].task.segments[1].cone.from_tube = true;
  configs[4].task.segments[1].positioning.tolerance_m = 5e-6F;
  int n = 0;
  for (vf::FixtureConfig& cfg : configs) {
    cfg.admittance = {0.005F, 0.0F};
    cfg.scaling.v_max = 0.01F;
    cfg.k_d = 300;
    vf::VirtualFixture fixture(cfg, &path, &tracker);
    CHECK_TRUE(fixture.problem().ok());
    for (float a : specials)
      for (float b : specials) {
        const vf::FixtureOutput out = fixture.step({Vec3(a, b, 0), Vec3(b, a, 1)});
        CHECK_TRUE(vf::is_finite(out.v));
        CHECK_TRUE(out.v.norm() <= 0.0100001F);
        ++n;
      }
  }
  CHECK_EQUAL(5 * 9 * 9, n);
}

// --- sphere_on_path's path check, spread over ticks (vf::ChordCheck) -------

namespace {

// The full walk as it ran on every tick before the check was spread: every
// vertex from cp.segment + 1 to s_end_m within the fixture along the chord
// from cp.point. The oracle of the tests below.
bool full_walk_passes(const vf::Path& path, const vf::ClosestPoint& cp, const vf::ChordFixture& f) {
  const Vec3 chord = f.target - cp.point;
  const Real chord_length = std::sqrt(chord.squaredNorm());
  if (!(chord_length > f.slack_m)) return true;
  const Vec3 u = chord / chord_length;
  for (std::size_t i = cp.segment + 1; i < path.size() && path.arc_length(i) < f.s_end_m; ++i) {
    const Vec3 d = f.target - path.vertex(i);
    const Real along = d.dot(u);
    const Real bound = f.slack_m + (along > Real(0) ? along * f.tan_alpha : Real(0));
    if (along < -f.slack_m || (d - along * u).squaredNorm() > bound * bound) return false;
  }
  return true;
}

std::size_t vertices_in_range(const vf::Path& path, const vf::ClosestPoint& cp, const vf::ChordFixture& f) {
  std::size_t n = 0;
  for (std::size_t i = cp.segment + 1; i < path.size() && path.arc_length(i) < f.s_end_m; ++i) ++n;
  return n;
}

// A chord start on vertex `segment`'s segment (the tests set it by hand).
vf::ClosestPoint chord_start(const vf::Path& path, std::size_t segment, const Vec3& point) {
  vf::ClosestPoint cp;
  cp.point = point;
  cp.segment = segment;
  cp.s_m = path.arc_length(segment);
  cp.valid = true;
  return cp;
}

// A straight path along x, `spacing_m` apart, from x = 0, with vertex
// `spike` (0: none) lifted by spike_m in y.
template <std::size_t N>
void line_path(vf::PathBuffer<N>& path, std::size_t vertices, float spacing_m, std::size_t spike = 0,
               float spike_m = 0) {
  path.clear();
  for (std::size_t i = 0; i < vertices; ++i) {
    const float y = (spike != 0 && i == spike) ? spike_m : 0.0F;
    CHECK_TRUE(path.append(Vec3(spacing_m * static_cast<float>(i), y, 0)) == vf::PathAppend::Ok);
  }
}

// The tube then cone of II-C3, switching by progress at the target's arc
// length s_m, and the fixture its path check holds the path to.
vf::FixtureConfig progress_task(const Vec3& x_t, float mu, float s_m) {
  vf::FixtureConfig cfg = task_base();
  vf_test::tube_then_cone(cfg.task, x_t, mu);
  cfg.task.segments[0].advance.kind = vf::AdvanceKind::SphereOnPath;
  cfg.task.segments[0].advance.s_m = s_m;
  return cfg;
}

vf::ChordFixture cone_from_tube_fixture(const vf::FixtureConfig& cfg) {
  const vf::TaskSegment& tube = cfg.task.segments[0];
  const float r = tube.tube.radius_m;
  const float mu = tube.advance.radius_m;
  vf::ChordFixture f;
  f.target = cfg.task.segments[1].target;
  f.s_end_m = tube.advance.s_m;
  f.tan_alpha = r / std::sqrt(mu * mu - r * r);
  f.slack_m = tube.tube.epsilon_m;
  return f;
}

// A target segment's fixture at x = 15 mm on line_path: a cylinder of
// rho = 0.5 mm about the chord.
vf::ChordFixture rho_fixture_at_15mm() {
  vf::ChordFixture f;
  f.target = Vec3(0.015F, 0, 0);
  f.s_end_m = 0.015F;
  f.slack_m = 0.0005F;
  return f;
}

// Ticks of a ChordCheck at one chord start until it says true (at most
// `limit`); -1 if it never does.
int ticks_to_verdict(vf::ChordCheck& check, const vf::Path& path, const vf::ClosestPoint& cp,
                     const vf::ChordFixture& f, int limit) {
  for (int k = 1; k <= limit; ++k)
    if (check.step(path, cp, f)) return k;
  return -1;
}

}  // namespace

// A range that fits in one tick gets the full walk's verdict on that tick:
// random sines, chord starts and fixtures, every range length up to the
// budget and a little beyond.
TEST(Task, testThatChordCheckGivesTheFullWalksVerdictOnTheTickWhenTheRangeFits) {
  vf::PathBuffer<257> path;
  sine_path(path, 257);
  vf_test::Rng rng(15);
  int fitted = 0;
  int passed = 0;
  int spread = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const std::size_t segment = static_cast<std::size_t>(rng.uniform(0.0F, 240.0F));
    const std::size_t n = 1 + static_cast<std::size_t>(rng.uniform(0.0F, vf::kChordCheckVerticesPerTick + 4.0F));
    const std::size_t end = segment + 1 + n < path.size() ? segment + 1 + n : path.size() - 1;
    vf::ChordFixture f;
    f.target = path.vertex(end);
    f.s_end_m = path.arc_length(end);
    f.tan_alpha = rng.uniform(0.0F, 0.3F);
    f.slack_m = rng.uniform(0.0F, 0.002F);
    const Vec3 offset = rng.vec3(-0.002F, 0.002F);
    const vf::ClosestPoint cp = chord_start(path, segment, path.vertex(segment) + offset);
    vf::ChordCheck check;
    const bool verdict = check.step(path, cp, f);
    const bool expected = full_walk_passes(path, cp, f);
    if (vertices_in_range(path, cp, f) <= vf::kChordCheckVerticesPerTick) {
      ++fitted;
      CHECK_EQUAL(expected, verdict);
      CHECK_FALSE(check.pending());
      if (verdict) ++passed;
    } else {
      ++spread;
      CHECK_FALSE(verdict && !expected);
    }
  }
  CHECK_TRUE(fitted > 1000);
  CHECK_TRUE(passed > 100 && passed < fitted - 100);  // both verdicts are exercised
  CHECK_TRUE(spread > 100);
}

// A dense path whose range needs many ticks: with the tool holding still,
// the verdict comes after the walk's ticks, and the task switches on the tick
// after, no later than ceil(n / kChordMarginVerticesPerTick) + 1.
TEST(Task, testThatTaskSwitchesAfterALongPathCheckSpreadOverTicks) {
  static vf::PathBuffer<2048> path;
  line_path(path, 2001, 10e-6F);  // 20 mm, 10 um apart
  static vf::ClosestPointTrackerBuffer<2048> tracker;
  const vf::FixtureConfig cfg = progress_task(Vec3(0.015F, 0, 0), 0.01F, 0.015F);
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  CHECK_TRUE(fixture.problem().ok());
  const Vec3 x(0.006F, 0.0001F, 0);  // inside S(mu), 9 mm before the target's arc length
  // Tare the tracker's first answer (it may take a few ticks to certify).
  int first_valid = -1;
  int switch_tick = -1;
  vf::ClosestPoint cp_at_switch;
  for (int k = 0; k < 1000 && switch_tick < 0; ++k) {
    const vf::FixtureOutput out = fixture.step({x, Vec3(1, 0, 0)});
    const vf::ClosestPoint cp = vf::closest_point_global(path, x);
    if (first_valid < 0 && out.s_hat_m > 0) first_valid = k;
    if (out.task_segment == 1) {
      switch_tick = k;
      cp_at_switch = cp;
    }
  }
  CHECK_TRUE(first_valid >= 0);
  CHECK_TRUE(switch_tick > first_valid);
  const vf::ChordFixture f = cone_from_tube_fixture(cfg);
  const std::size_t n = vertices_in_range(path, cp_at_switch, f);
  CHECK_TRUE(n > 800);
  CHECK_TRUE(full_walk_passes(path, cp_at_switch, f));
  const int ticks = switch_tick - first_valid;
  const int fewest = static_cast<int>(n / (vf::kChordMarginVerticesPerTick + vf::kChordSkippedVerticesPerTick));
  const int most = static_cast<int>((n + vf::kChordMarginVerticesPerTick - 1) / vf::kChordMarginVerticesPerTick) + 1;
  CHECK_TRUE(ticks >= fewest);
  CHECK_TRUE(ticks <= most);
  // The same check alone: false (pending) on every tick before its verdict.
  vf::ChordCheck check;
  const int alone = ticks_to_verdict(check, path, cp_at_switch, f, 1000);
  CHECK_TRUE(alone >= fewest && alone <= most);
}

// A path that leaves the fixture (a spike of 1.5 mm, beside vertices with
// margins of a millimetre) is never passed, however long the tool stays
// inside S(mu) within mu of the target's arc length.
TEST(Task, testThatTaskNeverSwitchesWhileThePathLeavesTheFinishingFixture) {
  static vf::PathBuffer<2048> path;
  line_path(path, 2001, 10e-6F, 1200, 0.0015F);  // the spike at x = 12 mm
  static vf::ClosestPointTrackerBuffer<2048> tracker;
  const Vec3 x_t(0.015F, 0, 0);
  const float mu = 0.014F;
  const vf::FixtureConfig cfg = progress_task(x_t, mu, path.arc_length(1500));
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  const Vec3 x(0.006F, 0.0001F, 0);
  int on_path_ticks = 0;
  for (int k = 0; k < 3000; ++k) {
    const vf::FixtureOutput out = fixture.step({x, Vec3(1, 0, 0)});
    CHECK_EQUAL(0, out.task_segment);
    if (out.s_hat_m > 0 && std::fabs(out.s_hat_m - path.arc_length(1500)) <= mu && (x - x_t).norm() <= mu)
      ++on_path_ticks;
  }
  CHECK_TRUE(on_path_ticks > 2900);  // the first two conditions held all along
  CHECK_EQUAL(0U, fixture.task().switches());
  // The check alone agrees with the full walk.
  vf::ChordFixture f = cone_from_tube_fixture(cfg);
  const vf::ClosestPoint cp = vf::closest_point_global(path, x);
  CHECK_FALSE(full_walk_passes(path, cp, f));
  vf::ChordCheck check;
  CHECK_EQUAL(-1, ticks_to_verdict(check, path, cp, f, 3000));
  // Narrower spikes (0.3 mm beyond the wall there) anywhere in 3 mm: none is
  // passed over.
  for (std::size_t spike = 1000; spike < 1300; spike += 7) {
    line_path(path, 2001, 10e-6F, spike, 0.0011F);
    f.s_end_m = path.arc_length(1500);
    const vf::ClosestPoint start = chord_start(path, 600, Vec3(0.006F, 0, 0));
    CHECK_FALSE(full_walk_passes(path, start, f));
    vf::ChordCheck c;
    CHECK_EQUAL(-1, ticks_to_verdict(c, path, start, f, 200));
  }
}

// A check that passed against one chord is not used for a chord that turned
// too far, nor after p(s_hat) moved back before the check's first vertex;
// moving toward the target (along the chord) keeps it.
TEST(Task, testThatAPassedCheckIsNotUsedWhenTheChordStartMoves) {
  static vf::PathBuffer<2048> path;
  line_path(path, 2001, 10e-6F);
  const vf::ChordFixture f = rho_fixture_at_15mm();
  const vf::ClosestPoint a0 = chord_start(path, 100, Vec3(0.001F, 0, 0));
  vf::ChordCheck check;
  const int ticks = ticks_to_verdict(check, path, a0, f, 1000);
  CHECK_TRUE(ticks > 2);
  const Real tan_ok = check.last_tan_ok();
  CHECK_TRUE(tan_ok > 0);

  // Walk again to the tick before the verdict, then offer other chords.
  const auto passed_check = [&]() {
    vf::ChordCheck c;
    for (int k = 1; k < ticks; ++k) CHECK_FALSE(c.step(path, a0, f));
    CHECK_TRUE(c.pending());
    return c;
  };
  // Sideways by 0.8 mm: the full walk from there fails (the path lies 0.8 mm
  // off the new chord near its start), and the old verdict is not used.
  {
    vf::ChordCheck c = passed_check();
    const vf::ClosestPoint moved = chord_start(path, 400, Vec3(0.004F, 0.0008F, 0));
    CHECK_FALSE(full_walk_passes(path, moved, f));
    CHECK_FALSE(c.step(path, moved, f));
  }
  // Sideways by less than the angle allows: the full walk passes, and so
  // does the check.
  {
    vf::ChordCheck c = passed_check();
    const float side = 0.5F * tan_ok * 0.011F;
    const vf::ClosestPoint moved = chord_start(path, 400, Vec3(0.004F, side, 0));
    CHECK_TRUE(full_walk_passes(path, moved, f));
    CHECK_TRUE(c.step(path, moved, f));
  }
  // Toward the target along the chord: kept.
  {
    vf::ChordCheck c = passed_check();
    CHECK_TRUE(c.step(path, chord_start(path, 700, Vec3(0.007F, 0, 0)), f));
  }
  // Back before the check's first vertex (onto a stretch the check did not
  // examine): begun again, not passed.
  {
    vf::ChordCheck c = passed_check();
    CHECK_FALSE(c.step(path, chord_start(path, 50, Vec3(0.0005F, 0, 0)), f));
  }
}

// A tool whose chord turns erratically, faster than a long check can keep up
// with: while the range is long the check passes only where the full walk
// does, and mostly waits (the task stays on its segment); once the range fits
// in one tick it gets the full walk's verdict at once.
TEST(Task, testThatAChordThatKeepsTurningWaitsUntilTheRangeFits) {
  static vf::PathBuffer<2048> path;
  line_path(path, 2001, 10e-6F);
  const vf::ChordFixture f = rho_fixture_at_15mm();
  vf_test::Rng rng(7);
  vf::ChordCheck check;
  int walk_passes = 0;
  int verdicts = 0;
  for (int k = 0; k < 3000; ++k) {
    // p(s_hat) up to 0.8 mm to either side of the path, at random each tick:
    // the chord turns by up to 10 degrees a tick.
    const float side = rng.uniform(-0.0008F, 0.0008F);
    const vf::ClosestPoint cp = chord_start(path, 600, Vec3(0.006F, side, 0));
    const bool expected = full_walk_passes(path, cp, f);
    const bool verdict = check.step(path, cp, f);
    if (expected) ++walk_passes;
    if (verdict) ++verdicts;
    CHECK_FALSE(verdict && !expected);
  }
  CHECK_TRUE(walk_passes > 1000);
  CHECK_TRUE(verdicts < walk_passes / 10);
  // Within kChordCheckVerticesPerTick vertices of the end: decided at once.
  const std::size_t near_end = 1500 - vf::kChordCheckVerticesPerTick;
  const vf::ClosestPoint inside = chord_start(path, near_end, Vec3(path.vertex(near_end).x(), 0.0003F, 0));
  CHECK_TRUE(vertices_in_range(path, inside, f) <= vf::kChordCheckVerticesPerTick);
  CHECK_TRUE(full_walk_passes(path, inside, f));
  CHECK_TRUE(check.step(path, inside, f));
}
