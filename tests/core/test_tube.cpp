// The tube, eqs. (19)-(21): the law against an independent oracle, the
// continuity of c_tu across r and r - epsilon, the hard wall, and a long
// adversarial closed loop.
#include <Eigen/Dense>

#include "vf/fixture.hpp"
#include "vf/tube.hpp"

#include "support/allocation_counter.hpp"
#include "support/random.hpp"
#include "support/sine_path.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using vf::Real;
using vf::Vec3;
using Vec3d = Eigen::Vector3d;

namespace {

using vf_test::sine_path;

constexpr float kC = 0.005F;

// The fixture's output at x once the tracker, just reset, has certified its
// closest point: until then the fixture holds (D = 0), which would pass the
// tests below without testing the tube. A tool that holds still is
// certified within reacquire_tick_bound ticks.
template <std::size_t N>
vf::FixtureOutput step_certified(vf::VirtualFixture& fixture, const vf::ClosestPointTrackerBuffer<N>& tracker,
                                 const Vec3& x, const Vec3& f) {
  vf::FixtureOutput out;
  for (std::size_t tick = 0; tick < vf::reacquire_tick_bound(N); ++tick) {
    const std::uint32_t acquiring = tracker.stats().acquiring_ticks;
    out = fixture.step({x, f});
    if (tracker.stats().acquiring_ticks == acquiring) return out;
  }
  FAIL("the tracker did not certify a closest point within its bound");
  return out;
}

// Eqs. (19)-(21) and (6) in double, written from the paper.
Vec3d tube_oracle(const Vec3d& p, const Vec3d& t, const Vec3d& x, const Vec3d& f, double r,
                  double eps, int n, double k_d, double c_tau, double* c_tu_out) {
  const Vec3d e = p - x;
  const double en = e.norm();
  double c_tu = 1;
  if (en > r) {
    c_tu = c_tau;
  } else if (en > r - eps && e.dot(f) < 0) {
    c_tu = c_tau - std::pow((r - en) / eps, n) * (c_tau - 1);
  }
  const Vec3d e_t = en <= r ? Vec3d::Zero() : Vec3d((e / en) * (en - r));
  const double s = t.dot(f) > 0 ? 1.0 : (t.dot(f) < 0 ? -1.0 : 0.0);
  const Vec3d delta = s * t + k_d * e_t;
  const Vec3d u = delta.norm() > 1e-12 ? Vec3d(delta / delta.norm()) : Vec3d::Zero();
  const Eigen::Matrix3d D = u * u.transpose();
  *c_tu_out = c_tu;
  return static_cast<double>(kC) * (D + c_tu * (Eigen::Matrix3d::Identity() - D)) * f;
}

vf::FixtureConfig tube_config(Real r, Real eps, int n, Real k_d, Real c_tau) {
  vf::FixtureConfig cfg;
  cfg.kind = vf::FixtureKind::Tube;
  cfg.admittance = {kC, c_tau};
  cfg.k_d = k_d;
  cfg.tube = {r, eps, n};
  return cfg;
}

// A straight axis along x, 200 mm long, centred on the origin.
void straight_axis(vf::PathBuffer<2>& path) {
  path.clear();
  (void)path.append(Vec3(-0.1F, 0, 0));
  (void)path.append(Vec3(0.1F, 0, 0));
}

}  // namespace

TEST_GROUP(Tube){};

TEST(Tube, testThatTubeMatchesEquations19To21) {
  vf::PathBuffer<2> path;
  (void)path.append(Vec3(-0.1F, 0, 0));
  (void)path.append(Vec3(0.1F, 0.02F, 0.01F));
  vf::ClosestPointTrackerBuffer<2> tracker;
  vf_test::Rng rng(21);
  int band_hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const float c_tau = (i % 4 == 0) ? 0.0F : rng.uniform(0, 1);
    const int n = 1 + (i % 3);
    vf::VirtualFixture fixture(tube_config(0.002F, 0.0005F, n, 300, c_tau), &path, &tracker);
    // A point at a random distance in [0, 3 mm] from the axis.
    const Vec3 axis = vf::unit_or_zero(path.vertex(1) - path.vertex(0));
    const Vec3 w = rng.vec3(-1, 1);
    const Vec3 across = vf::unit_or_zero(w - axis * axis.dot(w));
    const float distance = rng.uniform(0, 0.003F);
    const Vec3 x = path.point_at(rng.uniform(0.05F, 0.15F)) + distance * across;
    const Vec3 f = rng.vec3(-3, 3);
    const vf::FixtureOutput out = fixture.step({x, f});
    const vf::ClosestPoint cp = vf::closest_point_global(path, x);
    double c_tu = 0;
    const Vec3d expected = tube_oracle(cp.point.cast<double>(), cp.tangent.cast<double>(), x.cast<double>(),
                                       f.cast<double>(), 0.002, 0.0005, n, 300, c_tau, &c_tu);
    const double en = (cp.point - x).cast<double>().norm();
    if (en > 0.0015 && en <= 0.002) ++band_hits;
    DOUBLES_EQUAL(c_tu, static_cast<double>(out.c_tau_eff), 2e-5);
    const bool hard_outside = c_tau == 0.0F && en > 0.002;
    if (!hard_outside) {
      // (Outside a hard tube the hard-wall rule applies; tested below.)
      CHECK_TRUE((out.v.cast<double>() - expected).norm() <= 2e-5 * static_cast<double>(kC * f.norm()));
    }
  }
  CHECK_TRUE(band_hits > 1000);
}

// c_tu is continuous in magnitude across r and r - epsilon: sampled finely on
// both sides, neighbouring samples differ by no more than the band's slope
// allows, including the two samples that straddle each edge.
TEST(Tube, testThatEffectiveCtauIsContinuousAcrossWallAndBandEdge) {
  vf::PathBuffer<2> path;
  straight_axis(path);
  vf::ClosestPointTrackerBuffer<2> tracker;
  const float r = 0.002F;
  const float eps = 0.0005F;
  for (int n = 1; n <= 4; ++n)
    for (float c_tau : {0.0F, 0.3F, 0.7F}) {
      vf::VirtualFixture fixture(tube_config(r, eps, n, 300, c_tau), &path, &tracker);
      const float step = 1e-7F;  // 0.1 um
      // The two edges, each sampled on both sides.
      for (float edge : {r, r - eps}) {
        float last = -1;
        float max_jump = 0;
        for (int k = -200; k <= 200; ++k) {
          const float y = edge + static_cast<float>(k) * step;
          // Outward push: e = (0, -y, 0), f = (0.3, 2, 0) has e . f < 0.
          const vf::FixtureOutput out = fixture.step({Vec3(0, y, 0), Vec3(0.3F, 2, 0)});
          if (last >= 0) max_jump = std::fmax(max_jump, std::fabs(out.c_tau_eff - last));
          last = out.c_tau_eff;
        }
        // Slope of eq. (19) in the band is at most n |1 - c_tau| / eps.
        const float allowed = static_cast<float>(n) * (1.0F - c_tau) / eps * step * 1.5F + 1e-6F;
        CHECK_TRUE(max_jump <= allowed);
      }
    }
}

// Eq. (19) attenuates only an outward push in the band (e . f < 0,
// strictly): a push along the wall (e . f = 0) moves freely, in every
// direction, as deeper inside.
TEST(Tube, testThatAPushAlongTheWallInTheBandIsFree) {
  vf::PathBuffer<2> path;
  straight_axis(path);
  vf::ClosestPointTrackerBuffer<2> tracker;
  vf::VirtualFixture fixture(tube_config(0.002F, 0.0005F, 1, 300, 0.3F), &path, &tracker);
  // 1.8 mm off the axis, in the band: e = (0, -0.0018, 0), and f has no y.
  const Vec3 f(0.5F, 0, 2);
  const vf::FixtureOutput out = fixture.step({Vec3(0, 0.0018F, 0), f});
  CHECK_EQUAL(1.0F, out.c_tau_eff);
  CHECK_TRUE((out.v - kC * f).norm() <= 1e-6F * kC * f.norm());
}

TEST(Tube, testThatHardTubeOutsideNeverMovesFurtherOut) {
  vf::PathBuffer<64> path;
  sine_path(path, 64);
  vf::ClosestPointTrackerBuffer<64> tracker;
  vf::VirtualFixture fixture(tube_config(0.0017F, 0.000425F, 1, 300, 0.0F), &path, &tracker);
  vf_test::Rng rng(22);
  int outside = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 x = path.point_at(rng.uniform(0, path.length_m())) + rng.vec3(-0.006F, 0.006F);
    const Vec3 f = (i % 3 == 0) ? Vec3(rng.vec3(-10, 10)) : Vec3(rng.vec3(-3, 3));
    tracker.reset();
    const vf::FixtureOutput out = step_certified(fixture, tracker, x, f);
    const vf::ClosestPoint cp = vf::closest_point_global(path, x);
    const Vec3 away = x - cp.point;  // the outward normal of the distance
    if (away.norm() <= 0.0017F) continue;
    ++outside;
    const float outward_speed = out.v.dot(away / away.norm());
    CHECK_TRUE(outward_speed <= 1e-6F * out.v.norm() + 1e-12F);
  }
  CHECK_TRUE(outside > 5000);
}

// The hard-wall rule keeps eq. (6)'s passivity: outside a hard tube no tick
// commands against the push (docs/fuzzing.md, "Passivity"), and where simply
// removing the outward part did not oppose the push, that is still the
// answer, bit for bit. Removing it alone opposed a push that is mostly
// outward at the outside of a corner (the tangential part left over runs
// against the push's own tangential part): there the tool now holds still
// or slides along the edge where both bounds meet.
TEST(Tube, testThatHardTubeOutsideNeverOpposesThePush) {
  // A zigzag of right-angled corners, and tool positions about them.
  vf::PathBuffer<8> path;
  for (int k = 0; k < 8; ++k) (void)path.append(Vec3(0.005F * static_cast<float>(k), k % 2 == 0 ? 0.0F : 0.005F, 0));
  vf::ClosestPointTrackerBuffer<8> tracker;
  const float r = 0.0017F;
  vf::VirtualFixture fixture(tube_config(r, 0.000425F, 1, 300, 0.0F), &path, &tracker);
  vf_test::Rng rng(23);
  int outside = 0;
  int corrected = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 x = path.vertex(1 + static_cast<std::size_t>(i % 6)) + rng.vec3(-0.004F, 0.004F);
    const Vec3 f = rng.vec3(-3, 3);
    tracker.reset();
    const vf::FixtureOutput out = step_certified(fixture, tracker, x, f);
    const vf::ClosestPoint cp = vf::closest_point_global(path, x);
    const Vec3 e = cp.point - x;
    if (e.norm() <= r) continue;
    ++outside;
    const float scale = kC * f.norm();  // the size of eq. (6)'s terms
    CHECK_TRUE(out.v.dot(f) >= -1e-5F * scale * f.norm());
    // The old rule, for comparison: v without its outward part.
    const Vec3 outward = -e / e.norm();
    const Vec3 u = out.direction;
    if (u.dot(f) < 0) continue;
    const Vec3 v6 = kC * u * u.dot(f);
    const float out_part = v6.dot(outward);
    const Vec3 removed = out_part > 0 ? Vec3(v6 - out_part * outward) : v6;
    if (removed.dot(f) >= 0) {
      CHECK_TRUE((out.v - removed).norm() <= 1e-6F * scale);
    } else {
      ++corrected;
      CHECK_TRUE(out.v.dot(outward) <= 1e-6F * scale);
    }
  }
  CHECK_TRUE(outside > 5000);
  CHECK_TRUE(corrected > 10);
}

// Why the hard-wall rule exists: eq. (6) with delta_tu of eq. (20), taken
// literally, moves the tool straight out under a pure outward push
// (signum(f . delta_p) = 0 leaves delta = k_d e_t, and D f = f). The
// fixture holds still instead.
TEST(Tube, testThatHardWallStopsThePureOutwardPushThatLiteralEq20Follows) {
  vf::PathBuffer<2> path;
  straight_axis(path);
  vf::ClosestPointTrackerBuffer<2> tracker;
  const vf::TubeConfig tube{0.002F, 0.0005F, 1};
  const Vec3 x(0, 0.003F, 0);  // 1 mm outside
  const Vec3 f(0, 2, 0);       // straight out
  const vf::ClosestPoint cp = vf::closest_point_global(path, x);
  const vf::Guidance g = vf::tube_guidance(tube, cp, x, f, 300, 0.0F);
  const Vec3 literal = vf::admittance_velocity(vf::Admittance{kC, g.c_tau}, g.delta, f);
  CHECK_TRUE(literal.y() > 0.009F);  // c f: out at full admittance
  vf::VirtualFixture fixture(tube_config(0.002F, 0.0005F, 1, 300, 0.0F), &path, &tracker);
  const vf::FixtureOutput out = fixture.step({x, f});
  CHECK_TRUE(out.v.isZero());
  // Pushing back in is followed.
  const vf::FixtureOutput in = fixture.step({x, Vec3(1, -2, 0)});
  CHECK_TRUE(in.v.y() < 0);
  // hard_wall = false is eq. (6) as printed.
  vf::FixtureConfig literal_cfg = tube_config(0.002F, 0.0005F, 1, 300, 0.0F);
  literal_cfg.tube.hard_wall = false;
  vf::VirtualFixture literal_fixture(literal_cfg, &path, &tracker);
  CHECK_TRUE((literal_fixture.step({x, f}).v - literal).norm() < 1e-9F);
}

TEST(Tube, testThatHardTubeInsideIsFree) {
  vf::PathBuffer<64> path;
  sine_path(path, 64);
  vf::ClosestPointTrackerBuffer<64> tracker;
  vf::VirtualFixture fixture(tube_config(0.0017F, 0.000425F, 1, 300, 0.0F), &path, &tracker);
  vf_test::Rng rng(23);
  for (int i = 0; i < 5000; ++i) {
    const Vec3 x = path.point_at(rng.uniform(0, path.length_m())) + rng.vec3(-0.0007F, 0.0007F);
    const Vec3 f = rng.vec3(-3, 3);
    tracker.reset();
    const vf::FixtureOutput out = step_certified(fixture, tracker, x, f);
    const vf::ClosestPoint cp = vf::closest_point_global(path, x);
    if (cp.distance_m > 0.0017F - 0.000425F) continue;  // deeper than the band
    CHECK_TRUE((out.v - kC * f).norm() <= 1e-6F * kC * f.norm());
  }
}

// 10^5 ticks of adversarial forces on an integrated tool: it never ends up
// more than epsilon outside the hard tube.
TEST(Tube, testThatHardTubeHoldsAdversarialClosedLoop) {
  vf::PathBuffer<65> path;
  sine_path(path, 65);
  vf::ClosestPointTrackerBuffer<65> tracker;
  const float r = 0.0017F;
  const float eps = 0.000425F;
  vf::FixtureConfig cfg = tube_config(r, eps, 1, 300, 0.0F);
  cfg.scaling.s1 = 1;
  cfg.scaling.s2 = 50;
  cfg.scaling.kappa = 0.003F;
  cfg.scaling.v_max = 0.01F;
  vf::VirtualFixture fixture(cfg, &path, &tracker);
  vf_test::Rng rng(24);
  const float dt = 0.01F;
  Vec3 x = path.point_at(0.01F);
  float worst_outside = -1;
  int outside_ticks = 0;
  int strategy = 0;
  Vec3 held = Vec3::Zero();
  // The adversary knows where the wall is: e and the tangent of the last tick.
  Vec3 away = Vec3::Zero();
  Vec3 tangent(1, 0, 0);
  for (int tick = 0; tick <= 100000; ++tick) {
    if (tick % 40 == 0) {
      strategy = static_cast<int>(rng.next() % 5);
      held = rng.vec3(-10, 10);
    }
    Vec3 f;
    switch (strategy) {
      case 0: f = rng.vec3(-10, 10); break;                 // noise
      case 1: f = 10.0F * away; break;                       // straight out
      case 2: f = 8.0F * away + 1.0F * tangent; break;       // out, a little along
      case 3: f = 6.0F * away - 6.0F * tangent; break;       // out and backward
      default: f = held; break;                              // a steady push
    }
    const vf::FixtureOutput out = fixture.step({x, f});
    // out.error is e at x (the tracker's exact closest point); every 16th
    // tick an independent global search confirms it.
    const float distance = out.error.norm();
    if (tick % 16 == 0)
      DOUBLES_EQUAL(static_cast<double>(vf::closest_point_global(path, x).distance_m),
                    static_cast<double>(distance), 1e-8);
    const float outside = distance - r;
    if (outside > 0) ++outside_ticks;
    worst_outside = std::fmax(worst_outside, outside);
    away = vf::unit_or_zero(-out.error);
    tangent = vf::unit_or_zero(out.direction - away * away.dot(out.direction));
    if (tangent.isZero()) tangent = Vec3(1, 0, 0);
    x += out.v * dt;
  }
  CHECK_TRUE(outside_ticks > 0);  // the adversary did reach the wall
  CHECK_TRUE(worst_outside <= eps);
}

TEST(Tube, testThatTubeTickDoesNotAllocate) {
  vf::PathBuffer<1024> path;
  sine_path(path, 1024);
  vf::ClosestPointTrackerBuffer<1024> tracker;
  vf::VirtualFixture fixture(tube_config(0.0017F, 0.000425F, 2, 300, 0.2F), &path, &tracker);
  vf_test::Rng rng(25);
  vf::FixtureInput in;
  in.x_a = path.vertex(0);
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
