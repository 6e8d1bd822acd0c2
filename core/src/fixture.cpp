#include "vf/fixture.hpp"

#include <Eigen/Geometry>

namespace vf {

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::Isotropic: return "isotropic";
    case Mode::Target: return "target";
    case Mode::Curve: return "curve";
    case Mode::Degenerate: return "degenerate";
    case Mode::Plane: return "plane";
    case Mode::Tube: return "tube";
    case Mode::Cone: return "cone";
    case Mode::FineFree: return "fine_free";
    case Mode::FineHard: return "fine_hard";
    case Mode::SnapVelocity: return "snap_velocity";
    case Mode::SnapAcceleration: return "snap_acceleration";
    case Mode::Reached: return "reached";
    case Mode::Invalid: return "invalid";
  }
  return "unknown";
}

const char* fixture_kind_name(FixtureKind k) {
  switch (k) {
    case FixtureKind::None: return "none";
    case FixtureKind::Target: return "target";
    case FixtureKind::Curve: return "curve";
    case FixtureKind::Plane: return "plane";
    case FixtureKind::Tube: return "tube";
    case FixtureKind::Cone: return "cone";
    case FixtureKind::Task: return "task";
  }
  return "unknown";
}

Guidance target_guidance(const Vec3& x_t, const Vec3& x_a, Real c_tau) {
  Guidance g;
  g.delta = x_t - x_a;  // eq. (7)
  g.error = g.delta;
  g.c_tau = c_tau;
  g.mode = Mode::Target;
  return g;
}

Guidance curve_guidance(const ClosestPoint& cp, const Vec3& x_a, const Vec3& f, Real k_d,
                        Real c_tau) {
  Guidance g;
  g.c_tau = c_tau;
  g.mode = Mode::Curve;
  if (!cp.valid) {
    g.mode = Mode::Degenerate;
    return g;
  }
  g.error = cp.point - x_a;                                         // eq. (12)
  g.delta = signum(f.dot(cp.tangent)) * cp.tangent + k_d * g.error;  // eq. (13)
  return g;
}

namespace {

// Hard walls (docs/fixture-format.md): outside a hard tube or cone no force
// may move the tool further out, and no command may oppose the push. Eq. (6)
// with c_tau = 0 gives v = c u (u . f); when u . f < 0 that runs along
// -delta, which carries the -k_d e part outward, so such a push holds still
// instead. What is left of an outward component (the outside of a polyline
// corner, a cone's -delta_t) is removed: v goes to the nearest velocity that
// neither leaves (v . outward <= 0) nor opposes f (v . f >= 0). That is v
// without its outward part when this does not oppose f; otherwise (v itself
// does not oppose f, eq. (6) being passive) the nearest point of the line
// where both bounds meet, along outward x f.
Vec3 hard_wall(const Vec3& v, const Vec3& u, const Vec3& f, const Vec3& outward) {
  if (u.dot(f) < Real(0)) return Vec3::Zero();
  const Real out = v.dot(outward);
  if (!(out > Real(0))) return v;
  const Vec3 along_wall = v - out * outward;
  if (!(along_wall.dot(f) < Real(0))) return along_wall;
  const Vec3 edge = unit_or_zero(outward.cross(f));
  return edge * edge.dot(v);
}

}  // namespace

FixtureOutput apply_admittance(const Guidance& g, const Admittance& a, const Scaling& s,
                               const Vec3& f) {
  FixtureOutput out;
  apply_admittance(g, a, s, f, out);
  return out;
}

void apply_admittance(const Guidance& g, const Admittance& a, const Scaling& s, const Vec3& f,
                      FixtureOutput& out) {
  out.mode = g.mode;
  out.error = g.error;
  out.c_tau_eff = g.c_tau;
  const Admittance effective{a.c, g.c_tau};
  if (g.n == 2) {
    out.direction = Vec3::Zero();
    out.v_admittance = admittance_velocity(effective, projector(g.plane), f);
  } else {
    out.direction = unit_or_zero(g.delta);
    if (out.direction.isZero() && g.mode != Mode::Isotropic) out.mode = Mode::Degenerate;
    out.v_admittance = admittance_velocity_unit(effective, out.direction, f);
    if (!g.hard_wall_outward.isZero())
      out.v_admittance = hard_wall(out.v_admittance, out.direction, f, g.hard_wall_outward);
  }
  const ScaledVelocity sv = scale_velocity(s, out.v_admittance);
  out.v = sv.v;
  out.k_f = sv.k_f;
  out.clamped = sv.clamped;
}

TaskSegment single_segment(const FixtureConfig& c) {
  TaskSegment seg;
  seg.kind = c.kind;
  seg.c_tau = c.admittance.c_tau;
  seg.k_d = c.k_d;
  seg.target = c.target;
  seg.plane = c.plane;
  seg.tube = c.tube;
  seg.cone = c.cone;
  seg.cone.from_tube = false;
  seg.positioning = c.positioning;
  return seg;
}

VirtualFixture::VirtualFixture(const FixtureConfig& config, const Path* path,
                               ClosestPointTracker* tracker)
    : config_(config), path_(path), tracker_(tracker) {
  configure();
}

void VirtualFixture::reset() {
  configure();
  if (tracker_ != nullptr) tracker_->reset();
}

void VirtualFixture::configure() {
  problem_ = check_fixture_config(config_);
  single_ = single_segment(config_);
  const bool cone = config_.kind == FixtureKind::Cone;
  // tan(alpha) once, at configuration time.
  runner_.activate(single_, cone ? tan_degrees(config_.cone.alpha_deg) : Real(0));
  task_.configure(config_.task);
  v_previous_ = Vec3::Zero();
}

ClosestPoint VirtualFixture::closest_point(const FixtureInput& in) {
  if (in.reference != nullptr) return *in.reference;
  if (path_ != nullptr && tracker_ != nullptr) return tracker_->update(*path_, in.x_a);
  return ClosestPoint();
}

FixtureOutput VirtualFixture::step(const FixtureInput& in) {
  FixtureOutput out;
  step(in, out);
  return out;
}

void VirtualFixture::step(const FixtureInput& in, FixtureOutput& out) {
  const Admittance& a = config_.admittance;
  if (!problem_.ok()) {
    out = FixtureOutput();
    out.mode = Mode::Invalid;
    out.c_tau_eff = 0;
    return;
  }
  const FixtureKind kind = config_.kind;
  // Built in place: the closest point only for the kinds that follow the path.
  const ClosestPoint cp = uses_path(kind) ? closest_point(in) : ClosestPoint();
  switch (kind) {
    case FixtureKind::None: {
      Guidance g;
      g.c_tau = 1;
      g.mode = Mode::Isotropic;
      apply_admittance(g, a, config_.scaling, in.f, out);
      break;
    }
    case FixtureKind::Curve:
      apply_admittance(curve_guidance(cp, in.x_a, in.f, config_.k_d, a.c_tau), a, config_.scaling, in.f, out);
      break;
    case FixtureKind::Target:
      if (!positioning_enabled(config_.positioning)) {
        apply_admittance(target_guidance(config_.target, in.x_a, a.c_tau), a, config_.scaling, in.f, out);
        break;
      }
      [[fallthrough]];
    case FixtureKind::Plane:
    case FixtureKind::Tube:
    case FixtureKind::Cone: {
      // Parameters set since the last tick take effect now.
      single_.c_tau = a.c_tau;
      const SegmentTick tick{a, config_.scaling, config_.control_period_s, &cp, v_previous_,
                             nullptr, 0};
      runner_.step(single_, tick, in, out);
      break;
    }
    case FixtureKind::Task:
      task_.step(config_.task, a, config_.scaling, config_.control_period_s, path_, tracker_,
                 in, v_previous_, out);
      break;
  }
  if (kind == FixtureKind::None || kind == FixtureKind::Curve ||
      (kind == FixtureKind::Target && !positioning_enabled(config_.positioning))) {
    // The fields apply_admittance does not give.
    out.reached = false;
    out.task_segment = 0;
    out.blend_weight = 0;
  }
  if (kind != FixtureKind::Task) {
    out.s_hat_m = cp.s_m;
    out.segment = static_cast<std::uint32_t>(cp.segment);
  }
  const CurvatureSpeedConfig& cs = config_.curvature_speed;
  if (cs.lateral_accel_mps2 > Real(0) && (in.reference != nullptr || path_ != nullptr) &&
      (out.mode == Mode::Curve || out.mode == Mode::Tube)) {
    const Real k = in.reference != nullptr ? in.reference_curvature_per_m
                                           : path_curvature_near(*path_, out.segment, out.s_hat_m, cs.lookahead_m);
    out.v = cap_speed(out.v, curvature_speed_limit(k, cs.lateral_accel_mps2), &out.clamped);
  }
  v_previous_ = out.v;
}

}  // namespace vf
