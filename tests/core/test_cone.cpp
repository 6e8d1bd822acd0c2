// The cone, eqs. (22)-(30), with the paper-notes readings: against an
// independent oracle, continuity of c_co across the wall and wall - epsilon,
// the hard wall, the tip switch, and a long adversarial closed loop.
#include <Eigen/Dense>

#include "vf/cone.hpp"
#include "vf/fixture.hpp"

#include "support/allocation_counter.hpp"
#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using vf::Real;
using vf::Vec3;
using Vec3d = Eigen::Vector3d;

namespace {

constexpr float kC = 0.005F;
const Vec3 kStart(0.035F, 0, 0);
const Vec3 kTarget(-0.035F, 0, 0);

struct ConeOracle {
  double c_co;
  Vec3d v;
  bool inside;
};

// Eqs. (22)-(30) and (6) in double, from the paper with the paper-notes
// readings (outward is f . eta < 0; (28) outside -> c_tau, band and outward
// -> c~, else 1).
ConeOracle cone_oracle(const Vec3d& x_s, const Vec3d& x_t, double alpha_deg, double eps, int n,
                       double k_d, double c_tau, const Vec3d& x, const Vec3d& f) {
  const Vec3d a = (x_t - x_s).normalized();                                     // (22)
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Vec3d n_perp = (I - a * a.transpose()) * (x_t - x);                     // (23)
  const Vec3d n_par = (a * a.transpose()) * (x_t - x);                          // (24)
  const double cone = std::tan(alpha_deg * M_PI / 180.0) * n_par.norm();       // (25)
  const bool inside = n_perp.norm() <= cone;                                    // (26)
  const Vec3d delta_t = x_t - x;
  const Vec3d eta = delta_t.cross(n_perp.cross(delta_t));                       // (27)
  const bool trans = cone - eps < n_perp.norm() && n_perp.norm() <= cone;
  double c_co = 1;                                                              // (28)
  if (!inside) {
    c_co = c_tau;
  } else if (trans && f.dot(eta) < 0) {
    c_co = c_tau - std::pow((cone - n_perp.norm()) / eps, n) * (c_tau - 1);
  }
  const Vec3d e_co = inside ? Vec3d::Zero() : Vec3d(n_perp * (n_perp.norm() - cone) / n_perp.norm());  // (30)
  const double s = f.dot(delta_t) > 0 ? 1.0 : (f.dot(delta_t) < 0 ? -1.0 : 0.0);
  const Vec3d delta = s * delta_t + k_d * e_co;                                 // (29)
  const Vec3d u = delta.norm() > 1e-12 ? Vec3d(delta / delta.norm()) : Vec3d::Zero();
  const Eigen::Matrix3d D = u * u.transpose();
  return {c_co, static_cast<double>(kC) * (D + c_co * (I - D)) * f, inside};
}

vf::FixtureConfig cone_config(Real alpha_deg, Real eps, int n, Real k_d, Real c_tau) {
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Cone;
  cfg.admittance = {kC, c_tau};
  cfg.k_d = k_d;
  cfg.target = kTarget;
  cfg.cone.start = kStart;
  cfg.cone.alpha_deg = alpha_deg;
  cfg.cone.epsilon_m = eps;
  cfg.cone.n = n;
  return cfg;
}

// A point at station `along` (m from the target toward the start) and
// distance `radius` from the axis, in a random direction about it.
Vec3 cone_point(vf_test::Rng& rng, float along, float radius) {
  const float phi = rng.uniform(0, 6.2831853F);
  return kTarget + Vec3(along, radius * std::cos(phi), radius * std::sin(phi));
}

}  // namespace

TEST_GROUP(Cone){};

TEST(Cone, testThatTanDegreesMatchesLibraryTangent) {
  double worst = 0;
  for (int i = 1; i < 8900; ++i) {
    const float deg = 0.01F * static_cast<float>(i);
    const double expected = std::tan(static_cast<double>(deg) * M_PI / 180.0);
    const double got = static_cast<double>(vf::tan_degrees(deg));
    worst = std::fmax(worst, std::fabs(got - expected) / expected);
  }
  CHECK_TRUE(worst < 2e-6);
  // III-F: a 10 mm base radius over 70 mm is an 8.13 degree half-angle.
  DOUBLES_EQUAL(10.0 / 70.0, static_cast<double>(vf::tan_degrees(8.13F)), 2e-4);
}

TEST(Cone, testThatConeMatchesEquations22To30) {
  vf_test::Rng rng(31);
  int band = 0;
  int outside = 0;
  for (int i = 0; i < 20000; ++i) {
    const float c_tau = (i % 4 == 0) ? 0.0F : rng.uniform(0, 1);
    const int n = 1 + (i % 3);
    const float alpha = rng.uniform(3, 30);
    vf::VirtualFixture fixture(cone_config(alpha, 0.0005F, n, 300, c_tau), nullptr, nullptr);
    const float along = rng.uniform(0.01F, 0.07F);
    const float wall = vf::tan_degrees(alpha) * along;
    const float radius = wall * rng.uniform(0.5F, 1.3F);
    const Vec3 x = cone_point(rng, along, radius);
    const Vec3 f = rng.vec3(-3, 3);
    const vf::FixtureOutput out = fixture.step({x, f});
    const ConeOracle o = cone_oracle(kStart.cast<double>(), kTarget.cast<double>(), alpha, 0.0005, n, 300,
                                     c_tau, x.cast<double>(), f.cast<double>());
    if (o.inside && radius > wall - 0.0005F) ++band;
    if (!o.inside) ++outside;
    CHECK_TRUE(out.mode == vf::Mode::Cone);
    DOUBLES_EQUAL(o.c_co, static_cast<double>(out.c_tau_eff), 3e-4);
    if (!(c_tau == 0.0F && !o.inside)) {
      CHECK_TRUE((out.v.cast<double>() - o.v).norm() <= 3e-4 * static_cast<double>(kC * f.norm()));
    }
  }
  CHECK_TRUE(band > 1000);
  CHECK_TRUE(outside > 4000);
}

TEST(Cone, testThatEffectiveCtauIsContinuousAcrossWallAndBandEdge) {
  const float eps = 0.0005F;
  const float along = 0.05F;
  for (int n = 1; n <= 3; ++n)
    for (float c_tau : {0.0F, 0.4F}) {
      vf::VirtualFixture fixture(cone_config(8.13F, eps, n, 300, c_tau), nullptr, nullptr);
      const float wall = vf::tan_degrees(8.13F) * along;
      const float step = 1e-7F;
      for (float edge : {wall, wall - eps}) {
        float last = -1;
        float max_jump = 0;
        for (int k = -200; k <= 200; ++k) {
          const float y = edge + static_cast<float>(k) * step;
          // Pushing outward (+y at y > 0), a little toward the target.
          const vf::FixtureOutput out = fixture.step({kTarget + Vec3(along, y, 0), Vec3(-0.3F, 2, 0)});
          if (last >= 0) max_jump = std::fmax(max_jump, std::fabs(out.c_tau_eff - last));
          last = out.c_tau_eff;
        }
        const float allowed = static_cast<float>(n) * (1.0F - c_tau) / eps * step * 1.5F + 1e-4F;
        CHECK_TRUE(max_jump <= allowed);
      }
    }
}

TEST(Cone, testThatHardConeOutsideNeverMovesFurtherOut) {
  vf_test::Rng rng(32);
  vf::VirtualFixture fixture(cone_config(8.13F, 0.0005F, 1, 300, 0.0F), nullptr, nullptr);
  const float t = vf::tan_degrees(8.13F);
  int outside = 0;
  for (int i = 0; i < 20000; ++i) {
    const float along = rng.uniform(0.005F, 0.07F);
    const Vec3 x = cone_point(rng, along, t * along * rng.uniform(1.0F, 3.0F));
    const Vec3 f = (i % 3 == 0) ? Vec3(rng.vec3(-10, 10)) : Vec3(rng.vec3(-3, 3));
    fixture.reset();
    const vf::FixtureOutput out = fixture.step({x, f});
    if (out.mode != vf::Mode::Cone) continue;
    // g(x) = |n_perp| - tan(alpha) |a . (x_t - x)|, positive outside.
    const auto g = [&](const Vec3& p) {
      const Vec3 d = kTarget - p;
      return std::sqrt(d.y() * d.y() + d.z() * d.z()) - t * std::fabs(d.x());
    };
    if (!(g(x) > 0)) continue;
    ++outside;
    // Its gradient with respect to x: the outward normal of the wall.
    const Vec3 d = kTarget - x;
    const float rho = std::sqrt(d.y() * d.y() + d.z() * d.z());
    const Vec3 n_out(t * vf::signum(d.x()), -d.y() / rho, -d.z() / rho);
    CHECK_TRUE(out.v.dot(n_out) <= 1e-5F * out.v.norm() + 1e-12F);
  }
  CHECK_TRUE(outside > 10000);
}

TEST(Cone, testThatHardConeInsideIsFree) {
  vf_test::Rng rng(33);
  vf::VirtualFixture fixture(cone_config(8.13F, 0.0005F, 1, 300, 0.0F), nullptr, nullptr);
  const float t = vf::tan_degrees(8.13F);
  for (int i = 0; i < 5000; ++i) {
    const float along = rng.uniform(0.02F, 0.07F);
    const Vec3 x = cone_point(rng, along, (t * along - 0.0005F) * rng.uniform(0, 0.99F));
    const Vec3 f = rng.vec3(-3, 3);
    const vf::FixtureOutput out = fixture.step({x, f});
    CHECK_TRUE((out.v - kC * f).norm() <= 1e-6F * kC * f.norm());
  }
}

TEST(Cone, testThatToolEnteringTipRegionSwitchesToFinePositioning) {
  vf::FixtureConfig cfg = cone_config(8.13F, 0.0005F, 1, 300, 0.0F);
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  const float tip_station = 0.0005F / vf::tan_degrees(8.13F);  // cone(x_a) = epsilon
  // On the axis, walking toward the target.
  const vf::FixtureOutput before = fixture.step({kTarget + Vec3(tip_station * 1.01F, 0, 0), Vec3(-1, 0, 0)});
  CHECK_TRUE(before.mode == vf::Mode::Cone);
  const vf::FixtureOutput after = fixture.step({kTarget + Vec3(tip_station * 0.99F, 0, 0), Vec3(-1, 0, 0)});
  CHECK_TRUE(after.mode == vf::Mode::FineHard);  // the default scheme
  // The frozen direction points at the target: a sideways push moves nothing
  // sideways (the switch blend still carries some of the velocity before it).
  const vf::FixtureOutput side = fixture.step({kTarget + Vec3(tip_station * 0.98F, 0, 0), Vec3(0, 3, 0)});
  CHECK_TRUE(std::fabs(side.v.y()) < 1e-9F && std::fabs(side.v.z()) < 1e-9F);
}

// 10^5 ticks of adversarial forces on an integrated tool starting at x_s:
// it never ends up more than epsilon outside the hard cone (the Euclidean
// distance to the wall is (|n_perp| - cone) cos(alpha)).
TEST(Cone, testThatHardConeHoldsAdversarialClosedLoop) {
  vf::FixtureConfig cfg = cone_config(8.13F, 0.0005F, 1, 300, 0.0F);
  cfg.scaling.s1 = 1;
  cfg.scaling.s2 = 50;
  cfg.scaling.kappa = 0.003F;
  cfg.scaling.v_max = 0.01F;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  vf_test::Rng rng(34);
  const float t = vf::tan_degrees(8.13F);
  const float cos_alpha = 1.0F / std::sqrt(1 + t * t);
  const float dt = 0.01F;
  Vec3 x = kStart;
  float worst = -1;
  int outside_ticks = 0;
  int fine_ticks = 0;
  int strategy = 0;
  Vec3 held = Vec3::Zero();
  for (int tick = 0; tick < 100000; ++tick) {
    const Vec3 d = kTarget - x;
    const Vec3 radial = vf::unit_or_zero(Vec3(0, -d.y(), -d.z()));  // away from the axis
    const Vec3 toward = vf::unit_or_zero(d);
    if (tick % 40 == 0) {
      strategy = static_cast<int>(rng.next() % 6);
      held = rng.vec3(-10, 10);
    }
    Vec3 f;
    switch (strategy) {
      case 0: f = rng.vec3(-10, 10); break;
      case 1: f = 10.0F * radial; break;
      case 2: f = 8.0F * radial + 2.0F * toward; break;
      case 3: f = 6.0F * radial - 4.0F * toward; break;  // out and back toward x_s
      case 4: f = 3.0F * toward + rng.vec3(-2, 2); break;  // come back in range
      default: f = held; break;
    }
    // Keep the walk within the cone's length: beyond x_s pull toward the target.
    if (x.x() > kStart.x()) f = Vec3(-3, 0, 0);
    const vf::FixtureOutput out = fixture.step({x, f});
    if (out.mode != vf::Mode::Cone) ++fine_ticks;
    x += out.v * dt;
    const Vec3 d2 = kTarget - x;
    const float g = std::sqrt(d2.y() * d2.y() + d2.z() * d2.z()) - t * std::fabs(d2.x());
    if (g > 0) ++outside_ticks;
    worst = std::fmax(worst, g * cos_alpha);
  }
  CHECK_TRUE(outside_ticks > 0);
  CHECK_TRUE(worst <= 0.0005F);
  (void)fine_ticks;
}

// Near the tip the fixture hands over to fine positioning; the adversary
// pushes there too, and the tool still never ends more than epsilon outside.
TEST(Cone, testThatHardConeHoldsAdversarialClosedLoopAtTheTip) {
  vf::FixtureConfig cfg = cone_config(8.13F, 0.0005F, 1, 300, 0.0F);
  cfg.scaling.v_max = 0.01F;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  vf_test::Rng rng(36);
  const float t = vf::tan_degrees(8.13F);
  const float cos_alpha = 1.0F / std::sqrt(1 + t * t);
  Vec3 x = kTarget + Vec3(0.01F, 0, 0);
  float worst = -1;
  int fine_ticks = 0;
  for (int tick = 0; tick < 20000; ++tick) {
    const Vec3 d = kTarget - x;
    const Vec3 radial = vf::unit_or_zero(Vec3(0, -d.y(), -d.z()));
    Vec3 f = rng.vec3(-6, 6) + 4.0F * radial;
    if (tick % 200 < 120) f += 3.0F * vf::unit_or_zero(d);  // back toward the tip
    if (x.x() > kTarget.x() + 0.02F) f = Vec3(-3, 0, 0);
    const vf::FixtureOutput out = fixture.step({x, f});
    if (out.mode == vf::Mode::FineHard) ++fine_ticks;
    x += out.v * 0.01F;
    const Vec3 d2 = kTarget - x;
    const float g = std::sqrt(d2.y() * d2.y() + d2.z() * d2.z()) - t * std::fabs(d2.x());
    worst = std::fmax(worst, g * cos_alpha);
  }
  CHECK_TRUE(fine_ticks > 100);
  CHECK_TRUE(worst <= 0.0005F);
}

// Eq. (25) takes |n_par|: past the target (a . (x_t - x_a) < 0) the cone
// mirrors the one before it, so its radius is never negative there.
TEST(Cone, testThatTheConeRadiusPastTheTargetIsTheMirrorOfTheOneBefore) {
  const vf::ConeGeometry cone = vf::make_cone(kStart, kTarget, 0.75F, 0.0005F, 1, true);
  const float d = 0.004F;  // the axis runs along -x, from kStart to kTarget
  const vf::ConeState before = vf::cone_state(cone, kTarget + Vec3(d, 0.001F, 0));
  const vf::ConeState past = vf::cone_state(cone, kTarget + Vec3(-d, 0.001F, 0));
  CHECK_TRUE(before.inside);
  CHECK_TRUE(past.inside);
  DOUBLES_EQUAL(0.003, static_cast<double>(before.cone_m), 1e-8);
  DOUBLES_EQUAL(0.003, static_cast<double>(past.cone_m), 1e-8);
}

// The tip region (cone(x_a) <= epsilon) lies in the sphere about x_t of
// radius epsilon / sin(alpha): the rim of the region, on the wall, is at
// exactly that distance from the target.
TEST(Cone, testThatTheTipRadiusReachesTheRimOfTheTipRegion) {
  const float tan_alpha = 0.75F;  // sin(alpha) = 0.6
  const float eps = 0.0006F;
  const vf::ConeGeometry cone = vf::make_cone(kStart, kTarget, tan_alpha, eps, 1, true);
  const Vec3 rim = kTarget + Vec3(eps / tan_alpha, eps, 0);
  DOUBLES_EQUAL(static_cast<double>(eps), static_cast<double>(vf::cone_state(cone, rim).cone_m), 1e-8);
  DOUBLES_EQUAL(0.001, static_cast<double>(cone.tip_radius_m), 1e-8);
  DOUBLES_EQUAL(static_cast<double>((rim - kTarget).norm()), static_cast<double>(cone.tip_radius_m), 1e-8);
}

TEST(Cone, testThatStartEqualToTargetIsRejected) {
  vf::FixtureConfig cfg = cone_config(8.13F, 0.0005F, 1, 300, 0.0F);
  cfg.cone.start = cfg.target;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  STRCMP_EQUAL("start", fixture.problem().key);
  CHECK_TRUE(fixture.step({Vec3(0, 0.01F, 0), Vec3(1, 1, 1)}).v.isZero());
  cfg.cone.start = kStart;
  cfg.cone.alpha_deg = 90;
  vf::VirtualFixture wide(cfg, nullptr, nullptr);
  STRCMP_EQUAL("alpha_deg", wide.problem().key);
}

TEST(Cone, testThatConeTickDoesNotAllocate) {
  vf::FixtureConfig cfg = cone_config(8.13F, 0.0005F, 1, 300, 0.0F);
  cfg.positioning.sphere_radius_m = 0.001F;
  cfg.positioning.scheme = vf::FineScheme::Acceleration;
  vf::VirtualFixture fixture(cfg, nullptr, nullptr);
  vf_test::Rng rng(35);
  vf_test::AllocationCounter counter;
  Vec3 x = kStart;
  for (int i = 0; i < 5000; ++i) {
    const Vec3 f = Vec3(-2, 0, 0) + rng.vec3(-2, 2);
    x += fixture.step({x, f}).v * 0.01F;
  }
  CHECK_EQUAL(0U, counter.count());
}
