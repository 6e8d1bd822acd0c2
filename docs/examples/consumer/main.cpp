// The smallest use of the core: a curve fixture (eqs. (9)-(13)) on a straight
// path, one tick of the admittance law (6) with scaling (31)-(32).
#include "vf/fixture.hpp"

int main() {
  vf::PathBuffer<64> path;
  (void)path.append(vf::Vec3(0, 0, 0));
  (void)path.append(vf::Vec3(0.1F, 0, 0));
  vf::ClosestPointTrackerBuffer<64> tracker;

  vf::FixtureConfig config;
  config.kind = vf::FixtureKind::Curve;
  config.admittance = {0.005F, 0.1F};  // c in (m/s)/N, c_tau
  config.k_d = 300;                    // 1/m
  vf::VirtualFixture fixture(config, &path, &tracker);

  // The tool 1 mm off the path, the hand pushing along it with 2 N.
  const vf::FixtureOutput out = fixture.step({vf::Vec3(0.05F, 0.001F, 0), vf::Vec3(2, 0, 0)});
  // Forward along x, and back toward the path in y.
  return out.v.x() > 0 && out.v.y() < 0 ? 0 : 1;
}
