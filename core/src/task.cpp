#include "vf/task.hpp"

#include <cmath>

namespace vf {

const char* advance_kind_name(AdvanceKind k) {
  switch (k) {
    case AdvanceKind::Never: return "never";
    case AdvanceKind::Sphere: return "sphere";
    case AdvanceKind::ArcLength: return "arc_length";
    case AdvanceKind::Reached: return "reached";
    case AdvanceKind::SphereOnPath: return "sphere_on_path";
  }
  return "unknown";
}

void SegmentRunner::activate(const TaskSegment& seg, Real tan_alpha) {
  plane_ = seg.kind == FixtureKind::Plane ? make_plane(seg.plane) : PlaneGeometry();
  cone_ = seg.kind == FixtureKind::Cone
              ? make_cone(seg.cone.start, seg.target, tan_alpha, seg.cone.epsilon_m, seg.cone.n,
                          seg.cone.hard_wall)
              : ConeGeometry();
  positioner_.reset();
}

namespace {

// II-C3: mu sin(alpha) = r, so tan(alpha) = r / sqrt(mu^2 - r^2).
Real cone_from_tube_tan_alpha(Real r, Real mu_m) {
  return mu_m > r ? r / std::sqrt(mu_m * mu_m - r * r) : Real(0);
}

// Whether the path from p(s_hat) on to arc length s_end_m lies within the
// finishing fixture built along the chord from p(s_hat) to the target: every
// vertex in between no farther from the chord than slack_m + along tan_alpha
// (along: how far before the target it lies, measured along the chord), and
// none beyond the target.
bool path_follows_chord(const Path& path, const ClosestPoint& cp, Real s_end_m, const Vec3& target,
                        Real tan_alpha, Real slack_m) {
  const Vec3 chord = target - cp.point;
  const Real chord_length = std::sqrt(chord.squaredNorm());
  if (!(chord_length > slack_m)) return true;
  const Vec3 u = chord / chord_length;
  // bound: Capacity of the PathBuffer; the tick of a task switch only
  for (std::size_t i = cp.segment + 1; i < path.size() && path.arc_length(i) < s_end_m; ++i) {
    const Vec3 d = target - path.vertex(i);
    const Real along = d.dot(u);
    const Real bound = slack_m + (along > Real(0) ? along * tan_alpha : Real(0));
    if (along < -slack_m || (d - along * u).squaredNorm() > bound * bound) return false;
  }
  return true;
}

}  // namespace

void SegmentRunner::activate_cone_from_tube(const TaskSegment& seg, const TubeConfig& tube,
                                            Real mu_m, const Vec3& x_s) {
  const Real tan_alpha = cone_from_tube_tan_alpha(tube.radius_m, mu_m);
  plane_ = PlaneGeometry();
  cone_ = make_cone(x_s, seg.target, tan_alpha, tube.epsilon_m, tube.n, tube.hard_wall);
  positioner_.reset();
}

Guidance SegmentRunner::guidance(const TaskSegment& seg, const ClosestPoint* cp,
                                 const FixtureInput& in) const {
  const ClosestPoint none;
  const ClosestPoint& c = cp != nullptr ? *cp : none;
  switch (seg.kind) {
    case FixtureKind::Target: return target_guidance(seg.target, in.x_a, seg.c_tau);
    case FixtureKind::Curve: return curve_guidance(c, in.x_a, in.f, seg.k_d, seg.c_tau);
    case FixtureKind::Plane: return plane_guidance(plane_, in.x_a, in.f, seg.k_d, seg.c_tau);
    case FixtureKind::Tube: return tube_guidance(seg.tube, c, in.x_a, in.f, seg.k_d, seg.c_tau);
    case FixtureKind::Cone:
      return cone_guidance(cone_, cone_state(cone_, in.x_a), in.f, seg.k_d, seg.c_tau);
    case FixtureKind::None:
    case FixtureKind::Task:
      break;
  }
  Guidance g;
  g.c_tau = 1;
  g.mode = Mode::Isotropic;
  return g;
}

Guidance blend_guidance(const Guidance& from, const Guidance& to, Real w) {
  if (from.n != 1 || to.n != 1) return to;
  const Vec3 u_new = unit_or_zero(to.delta);
  Vec3 u_old = unit_or_zero(from.delta);
  if (u_old.dot(u_new) < Real(0)) u_old = -u_old;  // D is the same for -delta
  Guidance g = to;
  g.delta = (Real(1) - w) * u_new + w * u_old;
  g.c_tau = (Real(1) - w) * to.c_tau + w * from.c_tau;
  return g;
}

FixtureOutput SegmentRunner::step(const TaskSegment& seg, const SegmentTick& tick,
                                  const FixtureInput& in) {
  FixtureOutput out;
  step(seg, tick, in, out);
  return out;
}

void SegmentRunner::step(const TaskSegment& seg, const SegmentTick& tick, const FixtureInput& in,
                         FixtureOutput& out) {
  const bool cone = seg.kind == FixtureKind::Cone;
  const ConeState cs = cone ? cone_state(cone_, in.x_a) : ConeState();
  // Built in place (no Guidance temporary to copy).
  Guidance g = cone ? cone_guidance(cone_, cs, in.f, seg.k_d, seg.c_tau) : guidance(seg, tick.cp, in);
  if (tick.blend_from != nullptr && tick.blend_weight > Real(0))
    g = blend_guidance(*tick.blend_from, g, tick.blend_weight);

  const bool positioning = (seg.kind == FixtureKind::Target && positioning_enabled(seg.positioning)) ||
                           (cone && cone_.valid);
  if (positioning) {
    const PositioningConfig& p = seg.positioning;
    const Real distance = std::sqrt((seg.target - in.x_a).squaredNorm());
    bool enter = p.sphere_radius_m > Real(0) && distance <= p.sphere_radius_m;
    Real switch_radius = p.sphere_radius_m;
    if (cone) {
      // II-C2: at the boundary of the tip region switch to final positioning.
      enter = enter || cs.in_tip_region;
      if (cone_.tip_radius_m > switch_radius) switch_radius = cone_.tip_radius_m;
    }
    PositioningTick pt{&p,      tick.admittance, tick.scaling, tick.period_s, seg.target,
                       tick.v_previous, enter, FinePositioner::kExitFactor * switch_radius};
    out = positioner_.step(pt, g, in);
  } else {
    apply_admittance(g, tick.admittance, tick.scaling, in.f, out);
    // The fields apply_admittance does not give.
    out.s_hat_m = 0;
    out.segment = 0;
    out.reached = false;
    out.task_segment = 0;
  }
  out.blend_weight = tick.blend_from != nullptr ? tick.blend_weight : Real(0);
}

void TaskRunner::configure(const TaskConfig& task) {
  for (std::size_t i = 0; i < kMaxTaskSegments; ++i) {
    const TaskSegment& seg = task.segments[i];
    // The only transcendental function of the fixtures, once, here.
    tan_alpha_[i] = (i < task.count && seg.kind == FixtureKind::Cone && !seg.cone.from_tube)
                        ? tan_degrees(seg.cone.alpha_deg)
                        : Real(0);
  }
  active_ = 0;
  blend_left_ = 0;
  switches_ = 0;
  have_path_point_ = false;
  previous_ = SegmentRunner();
  current_ = SegmentRunner();
  if (task.count > 0) current_.activate(task.segments[0], tan_alpha_[0]);
}

bool TaskRunner::finish_follows_path(const TaskConfig& task, const Path* path,
                                     const ClosestPoint& cp) const {
  const TaskSegment& seg = task.segments[active_];
  const TaskSegment& next = task.segments[active_ + 1];
  if (path == nullptr || !cp.valid) return true;
  if (next.kind == FixtureKind::Cone && next.cone.from_tube && seg.kind == FixtureKind::Tube)
    return path_follows_chord(*path, cp, seg.advance.s_m, next.target,
                              cone_from_tube_tan_alpha(seg.tube.radius_m, seg.advance.radius_m),
                              seg.tube.epsilon_m);
  if (next.kind == FixtureKind::Target && next.positioning.sphere_radius_m > Real(0))
    return path_follows_chord(*path, cp, seg.advance.s_m, next.target, Real(0),
                              next.positioning.sphere_radius_m);
  return true;
}

bool TaskRunner::advance_due(const TaskConfig& task, const Path* path, const ClosestPoint& cp,
                             const FixtureInput& in) const {
  const TaskSegment& seg = task.segments[active_];
  switch (seg.advance.kind) {
    case AdvanceKind::Never: return false;
    case AdvanceKind::Sphere:
      return (seg.advance.center - in.x_a).squaredNorm() <= seg.advance.radius_m * seg.advance.radius_m;
    case AdvanceKind::ArcLength: return cp.valid && cp.s_m >= seg.advance.s_m;
    case AdvanceKind::Reached: return current_.reached();
    case AdvanceKind::SphereOnPath:
      return cp.valid && std::fabs(cp.s_m - seg.advance.s_m) <= seg.advance.radius_m &&
             (seg.advance.center - in.x_a).squaredNorm() <= seg.advance.radius_m * seg.advance.radius_m &&
             finish_follows_path(task, path, cp);
  }
  return false;
}

void TaskRunner::switch_to_next(const TaskConfig& task, const ClosestPoint& cp) {
  const TaskSegment& old = task.segments[active_];
  previous_ = current_;
  ++active_;
  ++switches_;
  const TaskSegment& seg = task.segments[active_];
  if (seg.kind == FixtureKind::Cone && seg.cone.from_tube && old.kind == FixtureKind::Tube) {
    // II-C3: x_s is the path point of the last tool position before the
    // sphere was entered, i.e. of the previous tick.
    // Starting inside the sphere there is no previous tick: this tick's path
    // point stands in.
    const Vec3 x_s = have_path_point_ ? last_path_point_ : (cp.valid ? cp.point : old.advance.center);
    current_.activate_cone_from_tube(seg, old.tube, old.advance.radius_m, x_s);
  } else {
    current_.activate(seg, tan_alpha_[active_]);
  }
  blend_left_ = task.blend_samples;
}

void TaskRunner::step(const TaskConfig& task, const Admittance& a, const Scaling& s, Real period_s,
                      const Path* path, ClosestPointTracker* tracker, const FixtureInput& in,
                      const Vec3& v_previous, FixtureOutput& out) {
  const bool can_track = path != nullptr && tracker != nullptr;
  // Built in place: no ClosestPoint temporary to copy.
  bool have_cp = can_track && uses_path(task.segments[active_].kind);
  ClosestPoint cp = have_cp ? tracker->update(*path, in.x_a) : ClosestPoint();
  if (active_ + 1 < task.count && advance_due(task, path, cp, in)) switch_to_next(task, cp);
  const TaskSegment& seg = task.segments[active_];
  const TaskSegment& prev = task.segments[active_ > 0 ? active_ - 1 : 0];
  const bool blending = blend_left_ > 0 && active_ > 0;
  if (!have_cp && can_track && (uses_path(seg.kind) || (blending && uses_path(prev.kind)))) {
    cp = tracker->update(*path, in.x_a);
    have_cp = true;
  }

  SegmentTick tick{a, s, period_s, have_cp ? &cp : nullptr, v_previous, nullptr, 0};
  if (blending) {
    // The previous segment's guidance only while blending (no Guidance to
    // build on the other ticks).
    const Guidance from = previous_.guidance(prev, tick.cp, in);
    tick.blend_from = &from;
    tick.blend_weight = Real(blend_left_) / Real(task.blend_samples + 1);
    --blend_left_;
    current_.step(seg, tick, in, out);
  } else {
    current_.step(seg, tick, in, out);
  }
  if (have_cp && cp.valid && uses_path(seg.kind)) {
    last_path_point_ = cp.point;
    have_path_point_ = true;
    out.s_hat_m = cp.s_m;
    out.segment = static_cast<std::uint32_t>(cp.segment);
  }
  out.task_segment = static_cast<std::uint8_t>(active_);
}

}  // namespace vf
