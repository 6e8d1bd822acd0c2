// The per-tick entry point: curve and target fixtures, and no allocation.
#include "vf/fixture.hpp"

#include "support/allocation_counter.hpp"
#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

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
