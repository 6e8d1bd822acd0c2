// check_fixture_config: every key of the new fixture kinds, with the name it
// has in docs/fixture-format.md.
#include "vf/fixture.hpp"

namespace vf {
namespace {

struct Check {
  ConfigProblem problem;
  int segment = -1;
  // Records the first problem only.
  void fail(const char* key, const char* what) {
    if (!problem.ok()) return;
    problem.key = key;
    problem.problem = what;
    problem.segment = segment;
  }
  bool ok() const { return problem.ok(); }
};

bool positive(Real x) { return x > Real(0) && is_finite(x); }
bool non_negative(Real x) { return x >= Real(0) && is_finite(x); }
bool unit_interval(Real x) { return x >= Real(0) && x <= Real(1); }
bool shape_ok(int n) { return n >= 1 && n <= kMaxShapeExponent; }
bool non_negative(const Vec3& v) { return non_negative(v.x()) && non_negative(v.y()) && non_negative(v.z()); }

void check_plane(Check& c, const PlaneConfig& p) {
  if (!is_finite(p.point)) c.fail("point", "must be 3 finite numbers (m)");
  if (unit_or_zero(p.normal).isZero()) c.fail("normal", "must be a finite, non-zero vector");
}

void check_tube(Check& c, const TubeConfig& t) {
  if (!positive(t.radius_m)) c.fail("radius", "must be > 0 (m)");
  if (!positive(t.epsilon_m)) c.fail("epsilon", "must be > 0 (m)");
  if (!(t.epsilon_m <= t.radius_m)) c.fail("epsilon", "must not exceed radius (0 < epsilon <= r)");
  if (!shape_ok(t.n)) c.fail("n", "must be an integer in [1, 16]");
}

void check_cone_shape(Check& c, const ConeConfig& k, const Vec3& target) {
  if (!is_finite(k.start)) c.fail("start", "must be 3 finite numbers (m)");
  if (!is_finite(target)) c.fail("target", "must be 3 finite numbers (m)");
  if (unit_or_zero(target - k.start).isZero()) c.fail("start", "must differ from target (the axis, eq. (22))");
  if (!(k.alpha_deg > Real(0) && k.alpha_deg < Real(90))) c.fail("alpha_deg", "must be in (0, 90) degrees");
  if (!positive(k.epsilon_m)) c.fail("epsilon", "must be > 0 (m)");
  if (!shape_ok(k.n)) c.fail("n", "must be an integer in [1, 16]");
}

void check_positioning(Check& c, const PositioningConfig& p, const Scaling& s, Real period_s) {
  if (!non_negative(p.sphere_radius_m)) c.fail("positioning.sphere_radius", "must be >= 0 (m)");
  if (p.scheme == FineScheme::Velocity && !positive(p.k_c)) c.fail("positioning.k_c", "must be > 0 (1/s)");
  if (p.scheme == FineScheme::Acceleration) {
    if (!non_negative(p.k_v)) c.fail("positioning.k_v", "must be 3 numbers >= 0 (1/s)");
    if (!non_negative(p.k_p)) c.fail("positioning.k_p", "must be 3 numbers >= 0 (1/s^2)");
    if (!non_negative(p.reference_speed_mps)) c.fail("positioning.reference_speed", "must be >= 0 (m/s)");
    if (!positive(period_s)) c.fail("positioning.control_period", "must be > 0 (s)");
  }
  if (!non_negative(p.slow_radius_m)) c.fail("positioning.slow_radius", "must be >= 0 (m)");
  if (p.slow_radius_m > Real(0)) {
    if (!positive(p.slow_floor_mps)) c.fail("positioning.slow_floor", "must be > 0 (m/s)");
    if (!positive(s.v_max)) c.fail("positioning.slow_radius", "needs a finite scaling.v_max to reduce from");
  }
  if (!non_negative(p.tolerance_m)) c.fail("positioning.tolerance", "must be >= 0 (m)");
}

void check_common(Check& c, FixtureKind kind, Real k_d, const Vec3& target) {
  if ((kind == FixtureKind::Plane || kind == FixtureKind::Tube || kind == FixtureKind::Cone ||
       kind == FixtureKind::Curve) && !non_negative(k_d))
    c.fail("k_d", "must be >= 0 (1/m)");
  if ((kind == FixtureKind::Target || kind == FixtureKind::Cone) && !is_finite(target))
    c.fail("target", "must be 3 finite numbers (m)");
}

void check_task(Check& c, const FixtureConfig& cfg) {
  const TaskConfig& t = cfg.task;
  if (t.count == 0) c.fail("segment", "a task needs at least one [[task.segment]]");
  if (t.count > kMaxTaskSegments) c.fail("segment", "a task has at most 8 segments");
  if (!c.ok()) return;
  for (std::size_t i = 0; i < t.count; ++i) {
    const TaskSegment& s = t.segments[i];
    c.segment = static_cast<int>(i);
    const bool last = i + 1 == t.count;
    switch (s.kind) {
      case FixtureKind::Target:
      case FixtureKind::Curve:
      case FixtureKind::Plane:
      case FixtureKind::Tube:
      case FixtureKind::Cone:
        break;
      case FixtureKind::None:
      case FixtureKind::Task:
        c.fail("kind", "a segment is one of target, curve, plane, tube, cone");
        break;
    }
    if (!unit_interval(s.c_tau)) c.fail("c_tau", "must be in [0, 1]");
    check_common(c, s.kind, s.k_d, s.target);
    if (s.kind == FixtureKind::Plane) check_plane(c, s.plane);
    if (s.kind == FixtureKind::Tube) check_tube(c, s.tube);
    if (s.kind == FixtureKind::Cone) {
      if (s.cone.from_tube) {
        const TaskSegment* before = i > 0 ? &t.segments[i - 1] : nullptr;
        if (before == nullptr || before->kind != FixtureKind::Tube ||
            before->advance.kind != AdvanceKind::Sphere)
          c.fail("from_tube", "needs a tube segment before it that switches at a sphere");
        else if (!(before->advance.radius_m > before->tube.radius_m))
          c.fail("from_tube", "needs the switch radius mu of the tube before it to exceed its radius r (mu sin(alpha) = r)");
      } else {
        check_cone_shape(c, s.cone, s.target);
      }
    }
    if (s.kind == FixtureKind::Target || s.kind == FixtureKind::Cone)
      check_positioning(c, s.positioning, cfg.scaling, cfg.control_period_s);
    switch (s.advance.kind) {
      case AdvanceKind::Never:
        if (!last) c.fail("switch", "only the last segment may never switch");
        break;
      case AdvanceKind::Sphere:
        if (!positive(s.advance.radius_m)) c.fail("switch_radius", "must be > 0 (m)");
        if (!is_finite(s.advance.center)) c.fail("switch_center", "must be 3 finite numbers (m)");
        break;
      case AdvanceKind::ArcLength:
        if (!uses_path(s.kind)) c.fail("switch", "arc_length applies to curve and tube segments");
        if (!non_negative(s.advance.s_m)) c.fail("switch_s", "must be >= 0 (m)");
        break;
      case AdvanceKind::Reached:
        if (s.kind != FixtureKind::Target && s.kind != FixtureKind::Cone)
          c.fail("switch", "reached applies to target and cone segments");
        else if (!(s.positioning.tolerance_m > Real(0)))
          c.fail("switch", "reached needs positioning.tolerance > 0");
        break;
    }
  }
}

}  // namespace

ConfigProblem check_fixture_config(const FixtureConfig& cfg) {
  Check c;
  // None, Curve and Target without positioning are checked by their readers
  // exactly as before; only what the new kinds add is checked here.
  switch (cfg.kind) {
    case FixtureKind::None:
    case FixtureKind::Curve:
      break;
    case FixtureKind::Target:
      if (positioning_enabled(cfg.positioning))
        check_positioning(c, cfg.positioning, cfg.scaling, cfg.control_period_s);
      break;
    case FixtureKind::Plane:
      check_common(c, cfg.kind, cfg.k_d, cfg.target);
      check_plane(c, cfg.plane);
      break;
    case FixtureKind::Tube:
      check_common(c, cfg.kind, cfg.k_d, cfg.target);
      check_tube(c, cfg.tube);
      break;
    case FixtureKind::Cone:
      check_common(c, cfg.kind, cfg.k_d, cfg.target);
      check_cone_shape(c, cfg.cone, cfg.target);
      check_positioning(c, cfg.positioning, cfg.scaling, cfg.control_period_s);
      break;
    case FixtureKind::Task:
      check_task(c, cfg);
      break;
  }
  return c.problem;
}

}  // namespace vf
