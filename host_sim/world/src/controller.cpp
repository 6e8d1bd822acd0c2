#include "vfsim/world/controller.hpp"

#include <algorithm>

namespace vfsim::world {

namespace {
vf::Vec3 to_core(const Vec3d& v) { return v.cast<vf::Real>(); }
vf::Real real(double x) { return static_cast<vf::Real>(x); }
vf::Real limit(double x) { return x >= kNoLimit ? vf::kInfinity : real(x); }
}  // namespace

namespace {
vf::PositioningConfig positioning_config(const ControllerSpec& c) {
  vf::PositioningConfig p;
  p.sphere_radius_m = real(c.positioning.sphere_radius_m);
  p.scheme = c.positioning.scheme;
  p.k_c = real(c.positioning.k_c);
  p.reference_speed_mps = real(c.positioning.reference_speed_m_per_s);
  p.slow_radius_m = real(c.positioning.slow_radius_m);
  p.slow_floor_mps = real(c.positioning.slow_floor_m_per_s);
  p.slow_inside_sphere = c.positioning.slow_inside_sphere;
  p.tolerance_m = real(c.reached_tolerance_m);
  p.smoothing_samples = static_cast<std::uint16_t>(c.positioning.smoothing_samples);
  return p;
}
}  // namespace

vf::FixtureConfig make_fixture_config(const ControllerSpec& cfg) {
  vf::FixtureConfig f;
  f.admittance = vf::Admittance{real(cfg.c), real(cfg.c_tau)};
  f.scaling = vf::Scaling{real(cfg.s1), real(cfg.s2), limit(cfg.kappa), limit(cfg.v_max)};
  f.k_d = real(cfg.k_d);
  f.target = to_core(cfg.target);
  f.tube.radius_m = real(cfg.tube_radius_m);
  f.tube.epsilon_m = real(cfg.epsilon_m > 0 ? cfg.epsilon_m : cfg.tube_radius_m / 4);
  f.tube.n = cfg.shape_n;
  f.cone.start = to_core(cfg.cone_start);
  f.cone.alpha_deg = real(cfg.cone_alpha_deg);
  f.cone.epsilon_m = real(cfg.epsilon_m > 0 ? cfg.epsilon_m : 0.0005);
  f.cone.n = cfg.shape_n;
  f.positioning = positioning_config(cfg);
  f.curvature_speed.lateral_accel_mps2 = real(cfg.lateral_accel_m_per_s2);
  f.curvature_speed.lookahead_m = real(cfg.curvature_lookahead_m);
  switch (cfg.fixture) {
    case FixtureChoice::None: f.kind = vf::FixtureKind::None; break;
    case FixtureChoice::CurveVision: f.kind = vf::FixtureKind::None; break;  // stepped by hand below
    case FixtureChoice::Target: f.kind = vf::FixtureKind::Target; break;
    case FixtureChoice::Tube: f.kind = vf::FixtureKind::Tube; break;
    case FixtureChoice::Cone: f.kind = vf::FixtureKind::Cone; break;
    case FixtureChoice::CurveThenTarget:
    case FixtureChoice::TubeThenCone: {
      f.kind = vf::FixtureKind::Task;
      const bool tube = cfg.fixture == FixtureChoice::TubeThenCone;
      vf::TaskSegment& a = f.task.segments[0];
      a.kind = tube ? vf::FixtureKind::Tube : vf::FixtureKind::Curve;
      a.c_tau = real(cfg.c_tau);
      a.k_d = real(cfg.k_d);
      a.tube = f.tube;
      a.advance.kind = cfg.switch_by_progress ? vf::AdvanceKind::SphereOnPath : vf::AdvanceKind::Sphere;
      a.advance.center = to_core(cfg.target);
      a.advance.radius_m = real(cfg.switch_radius_m);
      if (cfg.switch_by_progress) a.advance.s_m = real(cfg.target_s_m);
      vf::TaskSegment& b = f.task.segments[1];
      b.kind = tube ? vf::FixtureKind::Cone : vf::FixtureKind::Target;
      b.c_tau = real(cfg.c_tau);
      b.k_d = real(cfg.k_d);
      b.target = to_core(cfg.target);
      b.cone = f.cone;
      b.cone.from_tube = tube;
      b.positioning = f.positioning;
      b.advance.kind = vf::AdvanceKind::Never;
      f.task.count = 2;
      break;
    }
  }
  return f;
}

void fill_path(vf::Path& path, const std::vector<Vec3d>& vertices) {
  if (vertices.empty()) return;
  // Thin the dense world polyline to the core's capacity.
  const std::size_t cap = path.capacity();
  const std::size_t stride = std::max<std::size_t>((vertices.size() + cap - 2) / (cap - 1), 1);
  for (std::size_t i = 0; i < vertices.size(); i += stride) path.append(to_core(vertices[i]));
  // The last vertex (refused as a duplicate when the stride already took it).
  path.append(to_core(vertices.back()));
}

}  // namespace vfsim::world
