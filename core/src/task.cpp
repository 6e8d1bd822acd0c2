#include "vf/task.hpp"

#include <cmath>
#include <limits>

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

// Whether vertex i lies before the end of the checked range.
bool in_range(const Path& path, std::size_t i, const ChordFixture& f) {
  return i < path.size() && path.arc_length(i) < f.s_end_m;
}

// What a walk of the range did: where it stopped, and whether it reached the
// end of the range or a vertex outside the fixture (`outside`).
struct ChordWalk {
  std::size_t next;
  bool done;
  bool outside;
};

// The full walk's test of the vertices from `next` on against the chord
// fixture along the unit chord u, at most kChordCheckVerticesPerTick of
// them: stops at the end of the range or at the first vertex outside.
ChordWalk walk_chord(const Path& path, std::size_t next, const Vec3& u, const ChordFixture& f) {
  // bound: kChordCheckVerticesPerTick
  for (std::size_t k = 0; k < kChordCheckVerticesPerTick; ++k, ++next) {
    if (!in_range(path, next, f)) return {next, true, false};
    const Vec3 d = f.target - path.vertex(next);
    const Real along = d.dot(u);
    const Real bound = f.slack_m + (along > Real(0) ? along * f.tan_alpha : Real(0));
    if (along < -f.slack_m || (d - along * u).squaredNorm() > bound * bound) return {next, true, true};
  }
  return {next, !in_range(path, next, f), false};
}

// A vertex's margin is reduced by this fraction of |d| + slack, so that the
// float rounding of the check (a few ulps) never decides it.
constexpr Real kChordMarginRounding = 1e-5F;
// E is capped at 1: a passed check holds for chords within 45 degrees of u0.
constexpr Real kChordMaxRatio = 1;

// Where a spread check stands between ticks.
struct SpreadWalk {
  std::size_t next;
  Real ratio;       // E so far
  Real covered_s_m; // the vertices up to this arc length are covered by a margin
};

// The spread check's test of the vertices from w.next on (see
// ChordCheck::step): at most kChordMarginVerticesPerTick examined, each
// within the fixture with margin >= 0, and at most kChordSkippedVerticesPerTick
// passed over as covered by the margin of the last one examined.
ChordWalk walk_chord_with_margin(const Path& path, const Vec3& u_in, const ChordFixture& f_in,
                                 SpreadWalk& w) {
  // Local copies, held in registers across the loop.
  const Vec3 u = u_in;
  const ChordFixture f = f_in;
  const Real wall_scale = Real(1) / (Real(1) + f.tan_alpha);
  Real ratio = w.ratio;
  Real covered_s = w.covered_s_m;
  std::size_t next = w.next;
  std::size_t examined = 0;
  ChordWalk walk{next, false, false};
  // bound: kChordMarginVerticesPerTick + kChordSkippedVerticesPerTick
  for (std::size_t k = 0; k < kChordMarginVerticesPerTick + kChordSkippedVerticesPerTick; ++k, ++next) {
    const Real s = next < path.size() ? path.arc_length(next) : f.s_end_m;
    if (!(s < f.s_end_m)) {
      walk.done = true;
      break;
    }
    if (s <= covered_s) continue;
    if (examined == kChordMarginVerticesPerTick) break;
    ++examined;
    const Vec3 d = f.target - path.vertex(next);
    const Real along = d.dot(u);
    const Real bound = f.slack_m + (along > Real(0) ? along * f.tan_alpha : Real(0));
    const Real offset2 = (d - along * u).squaredNorm();
    const Real distance = std::sqrt(along * along + offset2);
    const Real wall = (bound - std::sqrt(offset2)) * wall_scale;
    const Real behind = along + f.slack_m;
    const Real margin = (wall < behind ? wall : behind) - kChordMarginRounding * (distance + f.slack_m);
    if (!(margin >= Real(0))) {
      walk.done = true;
      walk.outside = true;
      break;
    }
    // The vertices within arc length `reach` after this one keep at least
    // half its margin, and lie at most `reach` farther from the target.
    const Real reach = Real(0.5) * margin / (Real(1) + kChordMarginRounding);
    const Real r = Real(0.5) * margin / (distance + reach);
    if (r < ratio) ratio = r;
    covered_s = s + reach;
  }
  walk.next = next;
  if (!walk.done) walk.done = !in_range(path, next, f);
  w.next = next;
  w.ratio = ratio;
  w.covered_s_m = covered_s;
  return walk;
}

}  // namespace

// Why a spread check's true verdict holds for this tick's chord. Let u0 be
// the check's unit chord, T the target, and c = T - a this tick's chord from
// a = p(s_hat). If |c| <= slack the full walk passes outright. Otherwise the
// full walk depends on a only through u = c / |c| and through its first
// vertex, cp.segment + 1, which is not before the check's first: it examines
// a subset of the check's vertices. Let theta be the angle between u and u0.
// When c.u0 > 0 and |c - (c.u0) u0| <= E (c.u0), tan(theta) <= E and so
// theta <= E.
// - One vertex. For v with d = T - v at angle phi to u0 (along0 =
//   |d| cos(phi), offset0 = |d| sin(phi)): turning u by theta moves phi by at
//   most theta, and sin and cos are 1-Lipschitz, so along and offset each
//   move by at most |d| theta, and bound = slack + max(along, 0) tan(alpha)
//   by at most |d| theta tan(alpha). The vertex therefore stays within when
//     along0 - |d| theta >= -slack and
//     offset0 + |d| theta (1 + tan(alpha)) <= bound0,
//   i.e. when theta <= margin / |d| with
//     margin = min(along0 + slack, (bound0 - offset0) / (1 + tan(alpha))).
// - The vertices passed over. margin, as a function of the point v, is
//   1-Lipschitz (along and offset are; bound is tan(alpha)-Lipschitz), and a
//   vertex w after v on the path lies within the arc length between them of
//   v. So every vertex within arc length reach = margin / 2 after v has a
//   margin of at least margin / 2 and a |d| of at most |d_v| + reach: theta
//   <= (margin / 2) / (|d_v| + reach) keeps all of them, v included, within.
// E is the least of these over the vertices examined (capped at 1), so theta
// <= E keeps every vertex of the full walk within. (A vertex at the target,
// |d| = 0, lies within for every chord.) The margins are taken a little
// smaller (kChordMarginRounding, with reach scaled to match) so that float
// rounding does not decide. Moving a along u0 does not turn the chord, so a
// tool heading for the target keeps a passed check.
bool ChordCheck::step(const Path& path, const ClosestPoint& cp, const ChordFixture& f,
                      const Vec3* previous_point) {
  const Vec3 chord = f.target - cp.point;
  const Real chord_length = std::sqrt(chord.squaredNorm());
  if (!(chord_length > f.slack_m)) {
    state_ = State::Idle;
    return true;
  }
  const std::size_t first = cp.segment + 1;
  if (!in_range(path, first + kChordCheckVerticesPerTick, f)) {
    // The range fits in this tick: the full walk, against this tick's chord.
    state_ = State::Idle;
    return !walk_chord(path, first, chord / chord_length, f).outside;
  }
  if (first < first_vertex_ || path.revision() != revision_) state_ = State::Idle;
  if (state_ == State::Passed) {
    const Real along = chord.dot(u_);
    if (along > Real(0) && (chord - along * u_).squaredNorm() <= min_ratio_ * min_ratio_ * along * along)
      return true;
    state_ = State::Idle;  // the chord has turned too far: begin again
  }
  if (state_ == State::Idle) {
    // The chord the check is likely to be compared with: from where p(s_hat)
    // will be if it goes on as it moved since the last tick, for as many ticks
    // as the last check that passed took. (Any unit u0 keeps the proof.)
    const Vec3 ahead =
        previous_point != nullptr ? Vec3(chord - (cp.point - *previous_point) * static_cast<Real>(last_ticks_)) : chord;
    const Real ahead_length = std::sqrt(ahead.squaredNorm());
    u_ = ahead_length > f.slack_m ? Vec3(ahead / ahead_length) : Vec3(chord / chord_length);
    ticks_ = 0;
    min_ratio_ = kChordMaxRatio;
    covered_s_m_ = -std::numeric_limits<Real>::infinity();
    first_vertex_ = first;
    next_vertex_ = first;
    revision_ = path.revision();
    state_ = State::Walking;
  }
  SpreadWalk w{next_vertex_, min_ratio_, covered_s_m_};
  const ChordWalk walk = walk_chord_with_margin(path, u_, f, w);
  next_vertex_ = w.next;
  min_ratio_ = w.ratio;
  covered_s_m_ = w.covered_s_m;
  if (ticks_ < UINT16_MAX) ++ticks_;
  if (walk.done && !walk.outside) last_ticks_ = ticks_;
  if (walk.done) state_ = walk.outside ? State::Idle : State::Passed;
  return false;  // a passed check is compared with the next tick's chord
}

void SegmentRunner::activate_cone_from_tube(const TaskSegment& seg, const TubeConfig& tube, Real tan_alpha,
                                            const Vec3& x_s) {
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
    // The only transcendental function of the fixtures, once, here; and a
    // cone from the tube before it takes its alpha from that tube (II-C3).
    const bool cone = i < task.count && seg.kind == FixtureKind::Cone;
    const TaskSegment& before = task.segments[i > 0 ? i - 1 : 0];
    if (cone && !seg.cone.from_tube) {
      tan_alpha_[i] = tan_degrees(seg.cone.alpha_deg);
    } else if (cone && i > 0 && before.kind == FixtureKind::Tube) {
      tan_alpha_[i] = cone_from_tube_tan_alpha(before.tube.radius_m, before.advance.radius_m);
    } else {
      tan_alpha_[i] = 0;
    }
  }
  active_ = 0;
  blend_left_ = 0;
  switches_ = 0;
  have_path_point_ = false;
  chord_check_.reset();
  previous_ = SegmentRunner();
  current_ = SegmentRunner();
  if (task.count > 0) current_.activate(task.segments[0], tan_alpha_[0]);
}

bool TaskRunner::finish_follows_path(const TaskConfig& task, const Path* path, const ClosestPoint& cp) {
  const TaskSegment& seg = task.segments[active_];
  const TaskSegment& next = task.segments[active_ + 1];
  if (path == nullptr || !cp.valid) return true;
  ChordFixture fixture;
  fixture.target = next.target;
  fixture.s_end_m = seg.advance.s_m;
  if (next.kind == FixtureKind::Cone && next.cone.from_tube && seg.kind == FixtureKind::Tube) {
    fixture.tan_alpha = tan_alpha_[active_ + 1];
    fixture.slack_m = seg.tube.epsilon_m;
  } else if (next.kind == FixtureKind::Target && next.positioning.sphere_radius_m > Real(0)) {
    fixture.slack_m = next.positioning.sphere_radius_m;
  } else {
    return true;
  }
  return chord_check_.step(*path, cp, fixture, have_path_point_ ? &last_path_point_ : nullptr);
}

bool TaskRunner::advance_due(const TaskConfig& task, const Path* path, const ClosestPoint& cp,
                             const FixtureInput& in) {
  const TaskSegment& seg = task.segments[active_];
  switch (seg.advance.kind) {
    case AdvanceKind::Never: return false;
    case AdvanceKind::Sphere:
      return (seg.advance.center - in.x_a).squaredNorm() <= seg.advance.radius_m * seg.advance.radius_m;
    case AdvanceKind::ArcLength: return cp.valid && cp.s_m >= seg.advance.s_m;
    case AdvanceKind::Reached: return current_.reached();
    case AdvanceKind::SphereOnPath:
      if (cp.valid && std::fabs(cp.s_m - seg.advance.s_m) <= seg.advance.radius_m &&
          (seg.advance.center - in.x_a).squaredNorm() <= seg.advance.radius_m * seg.advance.radius_m)
        return finish_follows_path(task, path, cp);
      chord_check_.reset();  // the check runs only on consecutive ticks with both conditions
      return false;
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
    current_.activate_cone_from_tube(seg, old.tube, tan_alpha_[active_], x_s);
  } else {
    current_.activate(seg, tan_alpha_[active_]);
  }
  blend_left_ = task.blend_samples;
  chord_check_.reset();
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
