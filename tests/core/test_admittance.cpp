// Eqs. (3)-(6), the closed form (15), velocity scaling (31)-(32) and the
// degenerate-direction rule.
#include <Eigen/Dense>

#include "vf/admittance.hpp"
#include "vf/fixture.hpp"
#include "vf/scaling.hpp"

#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cfloat>
#include <cmath>

using vf::Admittance;
using vf::Mat32;
using vf::Real;
using vf::Vec3;

TEST_GROUP(Admittance){};

// Eq. (15): the planar closed form with delta = (1, k_d y), against eq. (6).
TEST(Admittance, testThatClosedFormEq15MatchesGeneralLaw) {
  const float cs[] = {0.001F, 0.005F, 0.02F};
  const float c_taus[] = {0.0F, 0.3F, 0.6F, 1.0F};
  const float k_ds[] = {0.0F, 10.0F, 300.0F, 3000.0F};
  const float ys[] = {-0.01F, -0.001F, 0.0F, 0.0004F, 0.02F};
  const float fs[] = {-2.0F, -0.1F, 0.0F, 0.5F, 3.0F};
  int checked = 0;
  for (float c : cs)
    for (float c_tau : c_taus)
      for (float k_d : k_ds)
        for (float y : ys)
          for (float fx : fs)
            for (float fy : fs) {
              // Fixture
              const double kdy = static_cast<double>(k_d) * static_cast<double>(y);
              const double den = 1.0 + kdy * kdy;
              const double cd = c, ctd = c_tau, fxd = fx, fyd = fy;
              const double xd = cd * ((1 - ctd) / den + ctd) * fxd + cd * kdy * (1 - ctd) / den * fyd;
              const double yd = cd * kdy * (1 - ctd) / den * fxd + cd * (kdy * kdy * (1 - ctd) / den + ctd) * fyd;
              // Test
              const Vec3 delta(1.0F, k_d * y, 0.0F);
              const Vec3 v = vf::admittance_velocity(Admittance{c, c_tau}, delta, Vec3(fx, fy, 0.0F));
              // Assert
              const double scale = cd * (std::fabs(fxd) + std::fabs(fyd)) + 1e-12;
              DOUBLES_EQUAL(xd, static_cast<double>(v.x()), 2e-6 * scale);
              DOUBLES_EQUAL(yd, static_cast<double>(v.y()), 2e-6 * scale);
              DOUBLES_EQUAL(0.0, static_cast<double>(v.z()), 1e-12);
              ++checked;
            }
  CHECK_EQUAL(3 * 4 * 4 * 5 * 5 * 5, checked);
}

TEST(Admittance, testThatProjectorMatchesEq3ForRankOne) {
  vf_test::Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    const Vec3 d = rng.vec3(-2, 2);
    const vf::Mat3 expected = d * (d.transpose() * d).inverse() * d.transpose();
    CHECK_TRUE((vf::projector(d) - expected).cwiseAbs().maxCoeff() < 1e-5F);
  }
}

TEST(Admittance, testThatProjectorMatchesEq3ForRankTwo) {
  vf_test::Rng rng(2);
  for (int i = 0; i < 200; ++i) {
    Mat32 d;
    d.col(0) = rng.vec3(-1, 1);
    d.col(1) = rng.vec3(-1, 1);
    const Eigen::Matrix2f g = d.transpose() * d;
    if (std::fabs(g.determinant()) < 1e-3F) continue;
    const vf::Mat3 expected = d * g.inverse() * d.transpose();
    CHECK_TRUE((vf::projector(d) - expected).cwiseAbs().maxCoeff() < 1e-4F);
  }
}

TEST(Admittance, testThatRankDeficientPlaneProjectsOntoRemainingLine) {
  Mat32 d;
  d.col(0) = Vec3(1, 2, 3);
  d.col(1) = Vec3(2, 4, 6);
  const vf::Mat3 D = vf::projector(d);
  CHECK_TRUE((D - vf::projector(Vec3(1, 2, 3))).cwiseAbs().maxCoeff() < 1e-6F);
}

TEST(Admittance, testThatHardFixtureGivesVelocityParallelToDirection) {
  vf_test::Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 d = rng.vec3(-1, 1);
    const Vec3 f = rng.vec3(-5, 5);
    const Vec3 v = vf::admittance_velocity(Admittance{0.01F, 0.0F}, d, f);
    const Real cross = v.cross(d).norm();
    CHECK_TRUE(cross <= 1e-5F * v.norm() * d.norm() + 1e-12F);
  }
}

TEST(Admittance, testThatIsotropicGivesCTimesF) {
  vf_test::Rng rng(4);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 d = rng.vec3(-1, 1);
    const Vec3 f = rng.vec3(-5, 5);
    const Vec3 v = vf::admittance_velocity(Admittance{0.01F, 1.0F}, d, f);
    CHECK_TRUE((v - 0.01F * f).cwiseAbs().maxCoeff() <= 1e-7F);
  }
}

// paper-notes, Resolved: a direction with no length gives D = 0, v = c c_tau f.
TEST(Admittance, testThatResolvedDegenerateDirectionGivesZeroProjector) {
  const Vec3 f(1, -2, 3);
  const Vec3 v = vf::admittance_velocity(Admittance{0.01F, 0.3F}, Vec3(Vec3::Zero()), f);
  CHECK_TRUE((v - 0.01F * 0.3F * f).cwiseAbs().maxCoeff() < 1e-9F);
  const Vec3 hard = vf::admittance_velocity(Admittance{0.01F, 0.0F}, Vec3(1e-20F, 0, 0), f);
  CHECK_TRUE(hard.isZero());
  CHECK_TRUE(vf::projector(Vec3(Vec3::Zero())).isZero());
}

// A direction is a direction at any finite length: a vector whose squared
// norm overflows float (3e20 m) still gives its unit vector, not zero.
TEST(Admittance, testThatAHugeFiniteDirectionStillHasItsUnitVector) {
  const Vec3 u = vf::unit_or_zero(Vec3(3e20F, -4e20F, 0));
  CHECK_TRUE((u - Vec3(0.6F, -0.8F, 0)).cwiseAbs().maxCoeff() < 1e-6F);
  const Vec3 tiny = vf::unit_or_zero(Vec3(0, 3e-12F, 4e-12F));
  CHECK_TRUE((tiny - Vec3(0, 0.6F, 0.8F)).cwiseAbs().maxCoeff() < 1e-6F);
}

TEST(Admittance, testThatResolvedDegenerateTargetHoldsStillWhenHard) {
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Target;
  cfg.admittance = {0.01F, 0.0F};
  cfg.target = Vec3(0.01F, 0.02F, 0.0F);
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  const vf::FixtureOutput out = fixture.step({cfg.target, Vec3(3, 4, 5)});
  CHECK_TRUE(out.v.isZero());
  CHECK_TRUE(out.mode == vf::Mode::Degenerate);
}

// paper-notes, Resolved: |v| in eq. (31) is the admittance output before scaling.
TEST(Admittance, testThatResolvedScalingUsesUnscaledSpeed) {
  vf::Scaling s;
  s.s1 = 0.5F;
  s.s2 = 100.0F;
  s.kappa = 0.002F;
  const Vec3 v0(0.004F, 0, 0);
  const vf::ScaledVelocity sv = vf::scale_velocity(s, v0);
  // k_f = s1 (1 + s2 (|v0| - kappa)) = 0.5 * (1 + 100 * 0.002) = 0.6
  DOUBLES_EQUAL(0.6, static_cast<double>(sv.k_f), 1e-6);
  DOUBLES_EQUAL(0.0024, static_cast<double>(sv.v.x()), 1e-8);
  const vf::ScaledVelocity slow = vf::scale_velocity(s, Vec3(0.001F, 0, 0));
  DOUBLES_EQUAL(0.5, static_cast<double>(slow.k_f), 0);
}

TEST(Admittance, testThatVmaxClampsNormAndKeepsDirection) {
  vf_test::Rng rng(5);
  vf::Scaling s;
  s.s1 = 1.0F;
  s.s2 = 50.0F;
  s.kappa = 0.003F;
  s.v_max = 0.01F;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 v0 = rng.vec3(-0.05F, 0.05F);
    const vf::ScaledVelocity sv = vf::scale_velocity(s, v0);
    CHECK_TRUE(sv.v.norm() <= s.v_max * (1 + 1e-6F));
    CHECK_TRUE(sv.v.cross(v0).norm() <= 1e-6F * v0.norm());
    CHECK_TRUE(sv.v.dot(v0) >= 0);
  }
}

TEST(Admittance, testThatNoNaNOrInfComesOutOfFiniteInput) {
  const float specials[] = {0.0F, -0.0F, 1e-30F, -1e-30F, FLT_MIN, 1e-45F, 1.0F, -3.0F, 1e10F,
                            -1e10F, 3e38F, -3e38F, FLT_MAX};
  vf::Scaling s;
  s.s1 = 1;
  s.s2 = 50;
  s.kappa = 0.003F;
  s.v_max = 0.01F;
  int n = 0;
  for (float a : specials)
    for (float b : specials)
      for (float c_tau : {0.0F, 0.3F, 1.0F}) {
        const Vec3 delta(a, b, 0.5F * a);
        const Vec3 f(b, a, -b);
        vf::Guidance g;
        g.delta = delta;
        g.c_tau = c_tau;
        g.mode = vf::Mode::Target;
        const vf::FixtureOutput out = vf::apply_admittance(g, Admittance{0.005F, c_tau}, s, f);
        CHECK_TRUE(vf::is_finite(out.v));
        CHECK_TRUE(out.v.norm() <= 0.0100001F);
        ++n;
      }
  CHECK_EQUAL(13 * 13 * 3, n);
}
