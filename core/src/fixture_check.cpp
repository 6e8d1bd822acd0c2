// check_fixture_config: every key of every fixture kind, with the name it has
// in docs/fixture-format.md. The ranges are the parameter table's
// (vf/parameters.hpp); this file adds only what relates one key to another.
#include "vf/fixture.hpp"

namespace vf {
namespace {

struct Check {
  ConfigProblem problem;
  int segment = -1;
  // Records the first problem only.
  // A key whose value conflicts with another's.
  void fail(ParamKey key, const char* what, bool out_of_range = false) {
    if (!problem.ok()) return;
    problem.field = key;
    problem.key = param_info(key).name;
    problem.problem = what;
    problem.segment = segment;
    problem.out_of_range = out_of_range;
  }
  // A value outside the table's range.
  void fail(ParamKey key) { fail(key, param_info(key).problem, true); }
  void range(ParamKey key, Real v) {
    if (!param_ok(key, v)) fail(key);
  }
  void range(ParamKey key, const Vec3& v) {
    if (!param_ok(key, v)) fail(key);
  }
  bool ok() const { return problem.ok(); }
};

void check_plane(Check& c, const PlaneConfig& p) {
  c.range(ParamKey::PlanePoint, p.point);
  c.range(ParamKey::PlaneNormal, p.normal);
  if (unit_or_zero(p.normal).isZero()) c.fail(ParamKey::PlaneNormal, "must be a finite, non-zero vector");
}

void check_tube(Check& c, const TubeConfig& t) {
  c.range(ParamKey::TubeRadius, t.radius_m);
  c.range(ParamKey::Epsilon, t.epsilon_m);
  if (!(t.epsilon_m <= t.radius_m)) c.fail(ParamKey::Epsilon, "must not exceed radius (0 < epsilon <= r)");
  c.range(ParamKey::ShapeN, static_cast<Real>(t.n));
}

void check_cone_shape(Check& c, const ConeConfig& k, const Vec3& target) {
  c.range(ParamKey::ConeStart, k.start);
  if (unit_or_zero(target - k.start).isZero())
    c.fail(ParamKey::ConeStart, "must differ from target (the axis, eq. (22))");
  c.range(ParamKey::ConeAlphaDeg, k.alpha_deg);
  c.range(ParamKey::Epsilon, k.epsilon_m);
  c.range(ParamKey::ShapeN, static_cast<Real>(k.n));
}

void check_positioning(Check& c, const PositioningConfig& p, const Scaling& s) {
  c.range(ParamKey::SphereRadius, p.sphere_radius_m);
  c.range(ParamKey::KC, p.k_c);
  c.range(ParamKey::KV, p.k_v);
  c.range(ParamKey::KP, p.k_p);
  c.range(ParamKey::ReferenceSpeed, p.reference_speed_mps);
  c.range(ParamKey::SlowRadius, p.slow_radius_m);
  c.range(ParamKey::SlowFloor, p.slow_floor_mps);
  if (p.slow_radius_m > Real(0) && !is_finite(s.v_max))
    c.fail(ParamKey::SlowRadius, "needs a finite scaling.v_max to reduce from");
  c.range(ParamKey::Tolerance, p.tolerance_m);
  c.range(ParamKey::SmoothingSamples, static_cast<Real>(p.smoothing_samples));
}

// The keys of one segment that need nothing outside it.
void check_segment_fields(Check& c, const TaskSegment& s, const Scaling& scaling) {
  c.range(ParamKey::CTau, s.c_tau);
  c.range(ParamKey::KD, s.k_d);
  c.range(ParamKey::Target, s.target);
  if (s.kind == FixtureKind::Plane) check_plane(c, s.plane);
  if (s.kind == FixtureKind::Tube) check_tube(c, s.tube);
  if (s.kind == FixtureKind::Cone && !s.cone.from_tube) check_cone_shape(c, s.cone, s.target);
  if (s.kind == FixtureKind::Target || s.kind == FixtureKind::Cone) check_positioning(c, s.positioning, scaling);
  c.range(ParamKey::SwitchCenter, s.advance.center);
  switch (s.advance.kind) {
    case AdvanceKind::Never:
    case AdvanceKind::Reached:
      break;
    case AdvanceKind::Sphere:
      c.range(ParamKey::SwitchRadius, s.advance.radius_m);
      break;
    case AdvanceKind::SphereOnPath:
      c.range(ParamKey::SwitchRadius, s.advance.radius_m);
      c.range(ParamKey::SwitchS, s.advance.s_m);
      break;
    case AdvanceKind::ArcLength:
      c.range(ParamKey::SwitchS, s.advance.s_m);
      break;
  }
}

void check_shared(Check& c, const FixtureConfig& cfg) {
  c.range(ParamKey::C, cfg.admittance.c);
  c.range(ParamKey::S1, cfg.scaling.s1);
  c.range(ParamKey::S2, cfg.scaling.s2);
  c.range(ParamKey::Kappa, cfg.scaling.kappa);
  c.range(ParamKey::VMax, cfg.scaling.v_max);
  c.range(ParamKey::ControlPeriod, cfg.control_period_s);
  c.range(ParamKey::LateralAccel, cfg.curvature_speed.lateral_accel_mps2);
  c.range(ParamKey::CurvatureLookahead, cfg.curvature_speed.lookahead_m);
  if (cfg.kind == FixtureKind::Task) c.range(ParamKey::BlendSamples, static_cast<Real>(cfg.task.blend_samples));
}

void check_task(Check& c, const FixtureConfig& cfg) {
  const TaskConfig& t = cfg.task;
  if (t.count == 0) c.fail(ParamKey::Segment, "a task needs at least one [[task.segment]]");
  if (t.count > kMaxTaskSegments) c.fail(ParamKey::Segment, "a task has at most 8 segments");
  if (!c.ok()) return;
  // bound: kMaxTaskSegments (t.count is checked above)
  for (std::size_t i = 0; i < t.count; ++i) {
    const TaskSegment& s = t.segments[i];
    c.segment = static_cast<int>(i);
    const bool last = i + 1 == t.count;
    if (s.kind == FixtureKind::None || s.kind == FixtureKind::Task)
      c.fail(ParamKey::Kind, "a segment is one of target, curve, plane, tube, cone");
    check_segment_fields(c, s, cfg.scaling);
    if (s.kind == FixtureKind::Cone && s.cone.from_tube) {
      const TaskSegment* before = i > 0 ? &t.segments[i - 1] : nullptr;
      if (before == nullptr || before->kind != FixtureKind::Tube || (before->advance.kind != AdvanceKind::Sphere && before->advance.kind != AdvanceKind::SphereOnPath))
        c.fail(ParamKey::FromTube, "needs a tube segment before it that switches at a sphere");
      else if (!(before->advance.radius_m > before->tube.radius_m))
        c.fail(ParamKey::FromTube,
               "needs the switch radius mu of the tube before it to exceed its radius r (mu sin(alpha) = r)");
    }
    switch (s.advance.kind) {
      case AdvanceKind::Never:
        if (!last) c.fail(ParamKey::Switch, "only the last segment may never switch");
        break;
      case AdvanceKind::Sphere:
        break;
      case AdvanceKind::ArcLength:
        if (!uses_path(s.kind)) c.fail(ParamKey::Switch, "arc_length applies to curve and tube segments");
        break;
      case AdvanceKind::SphereOnPath:
        if (!uses_path(s.kind)) c.fail(ParamKey::Switch, "sphere_on_path applies to curve and tube segments");
        break;
      case AdvanceKind::Reached:
        if (s.kind != FixtureKind::Target && s.kind != FixtureKind::Cone)
          c.fail(ParamKey::Switch, "reached applies to target and cone segments");
        else if (!(s.positioning.tolerance_m > Real(0)))
          c.fail(ParamKey::Switch, "reached needs positioning.tolerance > 0");
        break;
    }
  }
}

}  // namespace

ConfigProblem check_fixture_config(const FixtureConfig& cfg) {
  Check c;
  check_shared(c, cfg);
  switch (cfg.kind) {
    case FixtureKind::None:
    case FixtureKind::Target:
    case FixtureKind::Curve:
    case FixtureKind::Plane:
    case FixtureKind::Tube:
    case FixtureKind::Cone:
      check_segment_fields(c, single_segment(cfg), cfg.scaling);
      if (cfg.kind == FixtureKind::Cone && cfg.cone.from_tube)
        c.fail(ParamKey::FromTube, "applies to a cone segment of a task only");
      break;
    case FixtureKind::Task:
      check_task(c, cfg);
      break;
  }
  return c.problem;
}

ConfigProblem check_segment(const TaskSegment& segment, int index, const Scaling& scaling) {
  Check c;
  c.segment = index;
  check_segment_fields(c, segment, scaling);
  return c.problem;
}

ConfigProblem check_shared_fields(const FixtureConfig& config) {
  Check c;
  check_shared(c, config);
  return c.problem;
}

}  // namespace vf
