#pragma once
// The task of II-C3 as the tests and vf-bench run it: a hard tube (k_d 300)
// that advances on the sphere S(mu) about x_t, then a hard cone built from the
// tube toward x_t.
#include "vf/fixture.hpp"

namespace vf_test {

inline void tube_then_cone(vf::TaskConfig& task, const vf::Vec3& x_t, vf::Real mu_m) {
  task.count = 2;
  vf::TaskSegment& along = task.segments[0];
  along.kind = vf::FixtureKind::Tube;
  along.c_tau = 0;
  along.k_d = 300;
  along.advance.kind = vf::AdvanceKind::Sphere;
  along.advance.center = x_t;
  along.advance.radius_m = mu_m;
  vf::TaskSegment& into = task.segments[1];
  into.kind = vf::FixtureKind::Cone;
  into.c_tau = 0;
  into.k_d = 300;
  into.target = x_t;
  into.cone.from_tube = true;
}

}  // namespace vf_test
