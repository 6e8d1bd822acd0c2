// The per-tick entry point: curve and target fixtures, no allocation, and
// the step written in place giving what the returned one gives.
#include "vf/fixture.hpp"

#include "support/allocation_counter.hpp"
#include "support/random.hpp"
#include "support/tube_then_cone.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include <CppUTest/TestHarness.h>

using vf::Real;
using vf::Vec3;

TEST_GROUP(Fixture){};

TEST(Fixture, testThatCurveFixturePullsBackTowardPath) {
  vf::PathBuffer<16> path;
  (void)path.append(Vec3(0, 0, 0));
  (void)path.append(Vec3(0.1F, 0, 0));
  vf::ClosestPointTrackerBuffer<16> tracker;
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Curve;
  cfg.admittance = {0.005F, 0.0F};
  cfg.k_d = 300;
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  const vf::FixtureOutput out = fixture.step({Vec3(0.05F, 0.001F, 0), Vec3(1, 0, 0)});
  // e = (0, -0.001, 0); delta = (1, -0.3, 0): moving forward and back down.
  CHECK_TRUE(out.v.x() > 0);
  CHECK_TRUE(out.v.y() < 0);
  DOUBLES_EQUAL(-0.001, static_cast<double>(out.error.y()), 1e-7);
  DOUBLES_EQUAL(-0.3 / std::sqrt(1.09), static_cast<double>(out.direction.y()), 1e-5);
  CHECK_TRUE(out.mode == vf::Mode::Curve);
}

TEST(Fixture, testThatSignumFollowsForceAlongTangent) {
  vf::PathBuffer<16> path;
  (void)path.append(Vec3(0, 0, 0));
  (void)path.append(Vec3(0.1F, 0, 0));
  vf::ClosestPointTrackerBuffer<16> tracker;
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Curve;
  cfg.admittance = {0.005F, 0.0F};
  cfg.k_d = 0;
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  const vf::FixtureOutput back = fixture.step({Vec3(0.05F, 0, 0), Vec3(-2, 1, 0)});
  DOUBLES_EQUAL(-0.01, static_cast<double>(back.v.x()), 1e-8);
  DOUBLES_EQUAL(0.0, static_cast<double>(back.v.y()), 1e-9);
}

TEST(Fixture, testThatTickDoesNotAllocate) {
  vf::PathBuffer<1024> path;
  for (int i = 0; i < 1024; ++i) {
    const float x = 0.07F * static_cast<float>(i) / 1023.0F;
    (void)path.append(Vec3(x, 0.035F * std::sin(6.2831853F * x / 0.07F), 0));
  }
  vf::ClosestPointTrackerBuffer<1024> tracker;
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Curve;
  cfg.admittance = {0.005F, 0.3F};
  cfg.scaling.s1 = 1;
  cfg.scaling.s2 = 50;
  cfg.scaling.kappa = 0.003F;
  cfg.scaling.v_max = 0.01F;
  cfg.k_d = 300;
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  vf_test::Rng rng(7);
  vf::FixtureInput in;
  {
    vf_test::AllocationCounter counter;
    for (int i = 0; i < 5000; ++i) {
      const Vec3 dx = rng.vec3(-1e-4F, 1e-4F);
      const Vec3 f = rng.vec3(-3, 3);
      in.x_a += dx;
      in.f = f;
      (void)fixture.step(in);
    }
    CHECK_EQUAL(0U, counter.count());
  }
}

// The counter itself must see allocations, or the test above proves nothing.
// (Each kind must count at least once; the allocator underneath may add its
// own bookkeeping allocations, as it does under the sanitizers.)
TEST(Fixture, testThatAllocationCounterSeesAllocations) {
  std::size_t seen_new = 0;
  std::size_t seen_malloc = 0;
  {
    vf_test::AllocationCounter counter;
    int* p = new int(3);
    seen_new = counter.count();
    delete p;
  }
  {
    vf_test::AllocationCounter counter;
    // Through a volatile pointer: the optimiser may drop a malloc/free pair.
    void* (*volatile allocate)(std::size_t) = std::malloc;
    void* m = allocate(16);
    seen_malloc = counter.count();
    std::free(m);
  }
  CHECK_TRUE(seen_new >= 1);
  CHECK_TRUE(seen_malloc >= 1);
}

namespace {

bool same_bits(Real a, Real b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

// Every field of a FixtureOutput, to the bit; the first that differs is named.
const char* first_difference(const vf::FixtureOutput& a, const vf::FixtureOutput& b) {
  if (!same_bits(a.v, b.v)) return "v";
  if (!same_bits(a.v_admittance, b.v_admittance)) return "v_admittance";
  if (!same_bits(a.direction, b.direction)) return "direction";
  if (!same_bits(a.c_tau_eff, b.c_tau_eff)) return "c_tau_eff";
  if (!same_bits(a.error, b.error)) return "error";
  if (!same_bits(a.k_f, b.k_f)) return "k_f";
  if (a.clamped != b.clamped) return "clamped";
  if (a.mode != b.mode) return "mode";
  if (!same_bits(a.s_hat_m, b.s_hat_m)) return "s_hat_m";
  if (a.segment != b.segment) return "segment";
  if (a.reached != b.reached) return "reached";
  if (a.task_segment != b.task_segment) return "task_segment";
  if (!same_bits(a.blend_weight, b.blend_weight)) return "blend_weight";
  return nullptr;
}

// No field at its default: a field the in-place step does not write shows.
vf::FixtureOutput stale_output() {
  vf::FixtureOutput o;
  o.v = o.v_admittance = o.direction = o.error = Vec3::Constant(7);
  o.c_tau_eff = o.k_f = o.s_hat_m = o.blend_weight = 7;
  o.clamped = o.reached = true;
  o.mode = vf::Mode::SnapAcceleration;
  o.segment = 77;
  o.task_segment = 7;
  return o;
}

// Two fixtures of one configuration, on their own trackers, through the same
// ticks: one returns its output, the other writes it over a stale one.
void check_in_place_step_matches(const vf::FixtureConfig& cfg, const Vec3& start, const Vec3& push_n,
                                 const char* name) {
  vf::PathBuffer<257> path;
  for (int i = 0; i < 257; ++i) {
    const float x = 0.07F * static_cast<float>(i) / 256.0F;
    (void)path.append(Vec3(x, 0.035F * std::sin(6.2831853F * x / 0.07F), 0));
  }
  vf::ClosestPointTrackerBuffer<257> tracker_a;
  vf::ClosestPointTrackerBuffer<257> tracker_b;
  vf::VirtualFixture returned(cfg, &path, &tracker_a);
  vf::VirtualFixture in_place(cfg, &path, &tracker_b);
  Vec3 x = start;
  for (int k = 0; k < 3000; ++k) {
    // The push turns slowly, so that the tool crosses walls and segments.
    const float turn = 0.002F * static_cast<float>(k);
    const Vec3 f(push_n.x() * std::cos(turn), push_n.y() + push_n.x() * std::sin(turn), push_n.z());
    const vf::FixtureInput in{x, f};
    const vf::FixtureOutput a = returned.step(in);
    vf::FixtureOutput b = stale_output();
    in_place.step(in, b);
    const char* field = first_difference(a, b);
    if (field != nullptr) {
      char what[96];
      std::snprintf(what, sizeof what, "%s, tick %d: field %s", name, k, field);
      FAIL(what);
    }
    x += a.v * 0.01F;
  }
}

}  // namespace

TEST(Fixture, testThatTheStepWrittenInPlaceGivesEveryFieldOfTheReturnedOne) {
  const Vec3 on_path(0.0005F, 0.0005F, 0);
  const Vec3 push(2, 0.3F, 0.1F);
  vf::FixtureConfig cfg;
  cfg.admittance = {0.005F, 0.3F};
  cfg.scaling.v_max = 0.01F;
  cfg.k_d = 300;
  cfg.kind = vf::FixtureKind::None;
  check_in_place_step_matches(cfg, on_path, push, "none");
  cfg.kind = vf::FixtureKind::Target;
  cfg.target = Vec3(0.03F, 0.01F, 0);
  check_in_place_step_matches(cfg, on_path, push, "target");
  cfg.positioning.sphere_radius_m = 0.002F;
  cfg.positioning.tolerance_m = 5e-6F;
  check_in_place_step_matches(cfg, on_path, push, "target with positioning");
  cfg.positioning = vf::PositioningConfig();
  cfg.kind = vf::FixtureKind::Curve;
  check_in_place_step_matches(cfg, on_path, push, "curve");
  cfg.kind = vf::FixtureKind::Plane;
  cfg.plane.normal = Vec3(0, 1, 1);
  check_in_place_step_matches(cfg, on_path, push, "plane");
  cfg.kind = vf::FixtureKind::Tube;
  cfg.admittance.c_tau = 0;
  check_in_place_step_matches(cfg, on_path, push, "hard tube");
  cfg.kind = vf::FixtureKind::Cone;
  cfg.cone.start = Vec3::Zero();
  cfg.target = Vec3(0.03F, 0.0F, 0);
  cfg.positioning.tolerance_m = 5e-6F;
  check_in_place_step_matches(cfg, on_path, push, "cone");
  cfg.positioning = vf::PositioningConfig();
  cfg.kind = vf::FixtureKind::Task;
  cfg.task.blend_samples = 10;
  vf_test::tube_then_cone(cfg.task, Vec3(0.0175F, 0.035F, 0), 0.005F);
  check_in_place_step_matches(cfg, on_path, push, "task: tube, then cone");
  cfg.kind = vf::FixtureKind::Tube;
  cfg.tube.radius_m = -1;  // rejected: Mode::Invalid on every tick
  check_in_place_step_matches(cfg, on_path, push, "invalid");
}
