// The plane fixture (n = 2): the generalisation (P1) of eq. (13) in
// vf/plane.hpp, checked against eq. (15), rotation invariance, the hard
// plane and the degenerate rule.
#include <Eigen/Dense>

#include "vf/fixture.hpp"
#include "vf/plane.hpp"

#include "support/allocation_counter.hpp"
#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using vf::Real;
using vf::Vec3;

namespace {

vf::FixtureConfig plane_config(const Vec3& point, const Vec3& normal, Real c_tau, Real k_d) {
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Plane;
  cfg.admittance = {0.005F, c_tau};
  cfg.k_d = k_d;
  cfg.plane.point = point;
  cfg.plane.normal = normal;
  return cfg;
}

vf::Mat3 random_rotation(vf_test::Rng& rng) {
  const Vec3 axis = vf::unit_or_zero(rng.vec3(-1, 1));
  const float angle = rng.uniform(-3.1F, 3.1F);
  return Eigen::AngleAxisf(angle, axis).toRotationMatrix();
}

}  // namespace

TEST_GROUP(Plane){};

// In the slice spanned by the push and the normal, (P1) is eq. (13), so the
// closed form (15) holds with y the tool's distance to the plane (e = (0, y)).
TEST(Plane, testThatPlaneMatchesClosedFormEq15InThePushNormalSlice) {
  const float c_taus[] = {0.0F, 0.3F, 0.6F, 1.0F};
  const float k_ds[] = {0.0F, 10.0F, 300.0F};
  const float ys[] = {-0.004F, -0.0005F, 0.0F, 0.0003F, 0.002F};
  const float fxs[] = {0.1F, 0.5F, 3.0F};
  const float fys[] = {-2.0F, 0.0F, 0.7F};
  int checked = 0;
  for (float c_tau : c_taus)
    for (float k_d : k_ds)
      for (float y : ys)
        for (float fx : fxs)
          for (float fy : fys) {
            // Fixture: the plane z-x (normal y) through the origin; the tool at
            // height -y, so e = (0, y, 0).
            vf::VirtualFixture fixture(plane_config(Vec3::Zero(), Vec3(0, 1, 0), c_tau, k_d), nullptr, nullptr);
            // Test
            const vf::FixtureOutput out = fixture.step({Vec3(0.01F, -y, 0.0F), Vec3(fx, fy, 0.0F)});
            // Assert: eq. (15)
            const double c = 0.005, ct = c_tau, fxd = fx, fyd = fy;
            const double kdy = static_cast<double>(k_d) * static_cast<double>(y);
            const double den = 1.0 + kdy * kdy;
            const double xd = c * ((1 - ct) / den + ct) * fxd + c * kdy * (1 - ct) / den * fyd;
            const double yd = c * kdy * (1 - ct) / den * fxd + c * (kdy * kdy * (1 - ct) / den + ct) * fyd;
            const double scale = c * (std::fabs(static_cast<double>(fx)) + std::fabs(static_cast<double>(fy)));
            DOUBLES_EQUAL(xd, static_cast<double>(out.v.x()), 2e-6 * scale);
            DOUBLES_EQUAL(yd, static_cast<double>(out.v.y()), 2e-6 * scale);
            DOUBLES_EQUAL(0.0, static_cast<double>(out.v.z()), 1e-6 * scale);
            CHECK_TRUE(out.mode == vf::Mode::Plane);
            ++checked;
          }
  CHECK_EQUAL(4 * 3 * 5 * 3 * 3, checked);
}

// The rule depends on the plane only, not on a basis: rotating the whole
// scene rotates the velocity.
TEST(Plane, testThatPlaneVelocityIsRotationInvariant) {
  vf_test::Rng rng(11);
  for (int i = 0; i < 500; ++i) {
    const Vec3 point = rng.vec3(-0.01F, 0.01F);
    const Vec3 normal = rng.vec3(-1, 1);
    const Vec3 x = rng.vec3(-0.02F, 0.02F);
    const Vec3 f = rng.vec3(-3, 3);
    const float c_tau = rng.uniform(0, 1);
    const vf::Mat3 rot = random_rotation(rng);
    vf::VirtualFixture a(plane_config(point, normal, c_tau, 200), nullptr, nullptr);
    vf::VirtualFixture b(plane_config(rot * point, rot * normal, c_tau, 200), nullptr, nullptr);
    const Vec3 va = a.step({x, f}).v;
    const Vec3 vb = b.step({rot * x, rot * f}).v;
    CHECK_TRUE((rot * va - vb).norm() <= 2e-5F * (va.norm() + 1e-6F));
  }
}

TEST(Plane, testThatHardPlaneKeepsMotionInPlaneWhenOnIt) {
  vf_test::Rng rng(12);
  const Vec3 normal = vf::unit_or_zero(Vec3(1, 2, -0.5F));
  vf::VirtualFixture fixture(plane_config(Vec3(0.01F, 0, 0), normal, 0.0F, 300), nullptr, nullptr);
  const vf::PlaneGeometry geom = vf::make_plane({Vec3(0.01F, 0, 0), normal});
  for (int i = 0; i < 1000; ++i) {
    // A point of the plane.
    const float a = rng.uniform(-0.02F, 0.02F);
    const float b = rng.uniform(-0.02F, 0.02F);
    const Vec3 x = geom.point + a * geom.u1 + b * geom.u2;
    const Vec3 f = rng.vec3(-3, 3);
    const Vec3 v = fixture.step({x, f}).v;
    // In the plane, and equal to c times the in-plane force.
    DOUBLES_EQUAL(0.0, static_cast<double>(v.dot(normal)), 1e-7 * (1 + static_cast<double>(x.norm()) * 300));
    const Vec3 f_in = f - normal * normal.dot(f);
    CHECK_TRUE((v - 0.005F * f_in).norm() <= 1e-4F * 0.005F * f.norm() + 5e-8F);
  }
}

TEST(Plane, testThatPushingAlongPlaneFromOffItReturnsToIt) {
  vf_test::Rng rng(13);
  const Vec3 normal(0, 0, 1);
  vf::VirtualFixture fixture(plane_config(Vec3::Zero(), normal, 0.0F, 300), nullptr, nullptr);
  for (int i = 0; i < 500; ++i) {
    const float height = rng.uniform(-0.005F, 0.005F);
    if (std::fabs(height) < 1e-5F) continue;
    const Vec3 x(rng.uniform(-0.02F, 0.02F), rng.uniform(-0.02F, 0.02F), height);
    const Vec3 f(rng.uniform(-3, 3), rng.uniform(-3, 3), 0.0F);  // along the plane
    if (f.norm() < 0.1F) continue;
    const vf::FixtureOutput out = fixture.step({x, f});
    // e = (0, 0, -height): the velocity closes the distance.
    CHECK_TRUE(out.v.z() * height < 0);
    DOUBLES_EQUAL(-static_cast<double>(height), static_cast<double>(out.error.z()), 1e-9);
  }
}

TEST(Plane, testThatPureNormalPushOnPlaneGivesCCtauF) {
  // On the plane (e = 0) with no in-plane force the first column vanishes and
  // D projects onto the in-plane u2: v = c c_tau f, as the degenerate rule.
  vf::VirtualFixture fixture(plane_config(Vec3::Zero(), Vec3(0, 0, 2), 0.3F, 300), nullptr, nullptr);
  const vf::FixtureOutput out = fixture.step({Vec3(0.01F, 0.02F, 0), Vec3(0, 0, 2)});
  CHECK_TRUE((out.v - 0.005F * 0.3F * Vec3(0, 0, 2)).norm() < 1e-9F);
  CHECK_TRUE(vf::is_finite(out.v));
}

TEST(Plane, testThatZeroNormalIsRejectedAndHoldsStill) {
  vf::FixtureConfig cfg = plane_config(Vec3::Zero(), Vec3::Zero(), 0.3F, 300);
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  CHECK_FALSE(fixture.problem().ok());
  STRCMP_EQUAL("normal", fixture.problem().key);
  const vf::FixtureOutput out = fixture.step({Vec3(0.01F, 0, 0), Vec3(1, 2, 3)});
  CHECK_TRUE(out.v.isZero());
  CHECK_TRUE(out.mode == vf::Mode::Invalid);
}

TEST(Plane, testThatPlaneTickDoesNotAllocate) {
  vf::VirtualFixture fixture(plane_config(Vec3::Zero(), Vec3(0, 1, 1), 0.2F, 300), nullptr, nullptr);
  vf_test::Rng rng(14);
  vf_test::AllocationCounter counter;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 x = rng.vec3(-0.01F, 0.01F);
    const Vec3 f = rng.vec3(-3, 3);
    (void)fixture.step({x, f});
  }
  CHECK_EQUAL(0U, counter.count());
}
