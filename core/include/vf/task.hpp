#pragma once
// Tasks (II-B3, II-C3): a fixed-capacity sequence of segments, each a fixture
// with a condition for moving on to the next.
// - Path then target: a curve (or tube) segment that advances at a sphere
//   S(mu) about x_t, then a target segment at x_t (with its own S(rho)).
// - Tubes then cone: a tube segment that advances at S(mu), then a cone with
//   ConeConfig::from_tube: mu sin(alpha) = r, and x_s the path point of the
//   last tool position before the sphere was entered.
// - At every switch the reference direction is blended over N ticks: the
//   k-th tick after the switch prefers unit((1 - w) u_new + w u_old), with
//   w = 1 - k/(N+1) and u_old the previous segment's direction evaluated at
//   the same tool position (the "time-weighted combination of delta_t(x_a)
//   and delta_c(x_a)" of II-B3); c_tau is blended the same way. u_old is first
//   turned to the side of u_new (D does not depend on the sign of delta), so
//   the blend never passes through zero.
// - At most one switch per tick, so a tick's cost stays bounded.
// All curve and tube segments follow the one path given to the fixture.
#include "vf/cone.hpp"
#include "vf/plane.hpp"
#include "vf/positioning.hpp"
#include "vf/tube.hpp"

namespace vf {

constexpr std::size_t kMaxTaskSegments = 8;

enum class AdvanceKind : std::uint8_t {
  Never,      // the last segment
  Sphere,     // |center - x_a| <= radius_m (S(mu) of II-B3)
  ArcLength,  // path segments: s_hat >= s_m
  Reached,    // target and cone segments: the target is reached
  // Path segments: switching by progress. Inside S(mu) (as Sphere) and with
  // the path progress within mu of the target's own arc length s_m:
  // |center - x_a| <= radius_m and |s_hat - s_m| <= radius_m. A path that
  // passes near its target earlier (a hairpin's near leg) does not switch
  // there. The switch also waits until the rest of the path up to s_m lies
  // within the finishing fixture that would be built along the chord from
  // p(s_hat) to the target (a cone from the tube: within its walls; a
  // target segment: within its fine-positioning radius rho of the chord), so
  // that a path that turns inside S(mu) is followed round the turn rather
  // than cut across.
  SphereOnPath,
};

const char* advance_kind_name(AdvanceKind k);

// SphereOnPath's path check (ChordCheck), per tick: at most this many path
// vertices under the full walk's test,
constexpr std::size_t kChordCheckVerticesPerTick = 8;
// or, in a check spread over ticks, at most this many under the test with a
// margin (about 1.5 times the cost of the full walk's test),
constexpr std::size_t kChordMarginVerticesPerTick = 2;
// and at most this many passed over, covered by the margin of a vertex
// examined before them (a load and a comparison each).
constexpr std::size_t kChordSkippedVerticesPerTick = 16;

struct Advance {
  AdvanceKind kind = AdvanceKind::Never;
  Vec3 center = Vec3::Zero();  // Sphere
  Real radius_m = 0;           // Sphere, SphereOnPath: mu
  Real s_m = 0;                // ArcLength; SphereOnPath: the target's arc length
};

// One segment. kind is Target, Curve, Plane, Tube or Cone; the task shares
// the admittance c and the scaling, each segment has its own c_tau.
struct TaskSegment {
  FixtureKind kind = FixtureKind::Curve;
  Real c_tau = 1;
  Real k_d = 0;                // 1/m
  Vec3 target = Vec3::Zero();  // Target and Cone: x_t
  PlaneConfig plane;
  TubeConfig tube;
  ConeConfig cone;
  PositioningConfig positioning;  // Target and Cone
  Advance advance;
};

struct TaskConfig {
  TaskSegment segments[kMaxTaskSegments];
  std::size_t count = 0;
  std::uint16_t blend_samples = 10;  // N of the direction blend at a switch; 0: off
};

// What a segment's step needs beside the segment itself.
struct SegmentTick {
  Admittance admittance;  // c shared; c_tau is taken from the segment
  Scaling scaling;
  Real period_s;
  const ClosestPoint* cp;  // for Curve and Tube
  Vec3 v_previous;
  const Guidance* blend_from;  // previous segment's guidance, or null
  Real blend_weight;           // w in [0, 1]
};

// The finishing fixture that SphereOnPath's path check holds the rest of the
// path to: along the chord from p(s_hat) to `target`, a vertex lies within it
// when it is no farther from the chord than slack_m + along tan_alpha (along:
// how far before the target it lies, measured along the chord) and not
// beyond the target by more than slack_m. A cone from the tube: epsilon and
// its tan(alpha); a target segment: its fine-positioning radius rho and 0.
struct ChordFixture {
  Vec3 target = Vec3::Zero();
  Real tan_alpha = 0;
  Real slack_m = 0;
  Real s_end_m = 0;  // the vertices checked are those before this arc length
};

// Whether the path from p(s_hat) on to s_end_m lies within a ChordFixture
// built along the chord from p(s_hat), with bounded work a tick.
// - When the vertices between cp.segment + 1 and s_end_m number at most
//   kChordCheckVerticesPerTick, they are all examined against this tick's
//   chord, and the verdict is that of the full walk, on the same tick.
// - Otherwise the check is spread over ticks against one unit chord u0
//   (from where p(s_hat) is predicted to be when the check ends, by its
//   motion over the last tick): each vertex examined must lie within the
//   fixture with a margin that keeps it, and the vertices after it within
//   half that margin of arc length, there for every chord within an angle
//   atan(E) of u0 (E: the least such ratio, see task.cpp); those vertices are
//   passed over. From the tick after the last vertex, the verdict is true on
//   a tick whose chord is within that angle of u0 and whose cp.segment + 1 is
//   not before the check's first vertex. The check begins again when a vertex
//   fails, when the chord has turned too far, when cp.segment + 1 falls
//   before the check's first vertex, or when the path changes.
// So a true verdict always means that the chord from this tick's p(s_hat)
// passes the full walk (the proof is in task.cpp). Liveness: a tool that
// holds still gets its verdict within ceil(n / kChordMarginVerticesPerTick)
// + 1 ticks for n vertices to examine (n < the path's capacity: 513 ticks at
// 1,024 vertices). A tool whose chord turns faster than the check keeps up
// with stays on its segment (the tube or curve it follows), the check
// beginning again; at the latest, once the vertices left fit in one tick,
// the verdict is the full walk's.
class ChordCheck {
 public:
  void reset() { state_ = State::Idle; }
  // One tick: this tick's verdict for the chord from cp.point (cp valid);
  // previous_point is p(s_hat) of the tick before, or null.
  bool step(const Path& path, const ClosestPoint& cp, const ChordFixture& fixture,
            const Vec3* previous_point = nullptr);
  // A check spread over ticks is under way, or has passed and waits for
  // this tick's chord to be compared with it.
  bool pending() const { return state_ != State::Idle; }
  // E of the last spread check that passed every vertex: it holds for a
  // chord within atan(E) of its u0.
  Real last_tan_ok() const { return min_ratio_; }

 private:
  enum class State : std::uint8_t { Idle, Walking, Passed };
  Vec3 u_ = Vec3::Zero();      // u0: the unit chord the check began with
  Real min_ratio_ = 0;         // E so far: the least margin / |target - v|
  Real covered_s_m_ = 0;       // the vertices up to this arc length are covered
  std::size_t first_vertex_ = 0;
  std::size_t next_vertex_ = 0;
  std::uint32_t revision_ = 0;
  std::uint16_t ticks_ = 0;       // ticks the check under way has run
  std::uint16_t last_ticks_ = 0;  // ticks the last check that passed took
  State state_ = State::Idle;
};

// Runs one segment: its geometry (computed on activation) and its
// fine-positioning state.
class SegmentRunner {
 public:
  // tan_alpha is used by Cone segments that are not built from a tube.
  void activate(const TaskSegment& seg, Real tan_alpha);
  // A cone built from a tube, II-C3: tan(alpha) = r / sqrt(mu^2 - r^2).
  void activate_cone_from_tube(const TaskSegment& seg, const TubeConfig& tube, Real tan_alpha, const Vec3& x_s);
  // The segment's guidance at the tool (no positioning), for blending.
  Guidance guidance(const TaskSegment& seg, const ClosestPoint* cp, const FixtureInput& in) const;
  FixtureOutput step(const TaskSegment& seg, const SegmentTick& tick, const FixtureInput& in);
  // The same, written into `out` in place (every field).
  void step(const TaskSegment& seg, const SegmentTick& tick, const FixtureInput& in, FixtureOutput& out);
  bool reached() const { return positioner_.reached(); }
  bool fine_positioning() const { return positioner_.engaged(); }
  const ConeGeometry& cone() const { return cone_; }

 private:
  PlaneGeometry plane_;
  ConeGeometry cone_;
  FinePositioner positioner_;
};

// Blends two guidances as described above (n = 1 only).
Guidance blend_guidance(const Guidance& from, const Guidance& to, Real w);

class TaskRunner {
 public:
  // Precomputes what is fixed (tan(alpha) of every fixed cone) and activates
  // segment 0.
  void configure(const TaskConfig& task);
  // One tick of the task, written into `out` in place (every field).
  void step(const TaskConfig& task, const Admittance& a, const Scaling& s, Real period_s,
            const Path* path, ClosestPointTracker* tracker, const FixtureInput& in,
            const Vec3& v_previous, FixtureOutput& out);
  std::size_t active() const { return active_; }
  std::uint32_t switches() const { return switches_; }
  const SegmentRunner& current() const { return current_; }

 private:
  bool advance_due(const TaskConfig& task, const Path* path, const ClosestPoint& cp,
                   const FixtureInput& in);
  // SphereOnPath: whether the rest of the path lies within the next
  // segment's fixture (see AdvanceKind::SphereOnPath), by chord_check_.
  bool finish_follows_path(const TaskConfig& task, const Path* path, const ClosestPoint& cp);
  void switch_to_next(const TaskConfig& task, const ClosestPoint& cp);

  SegmentRunner current_;
  SegmentRunner previous_;
  Real tan_alpha_[kMaxTaskSegments] = {};
  std::size_t active_ = 0;
  std::uint16_t blend_left_ = 0;
  std::uint32_t switches_ = 0;
  Vec3 last_path_point_ = Vec3::Zero();  // p(s_hat) of the previous tick
  bool have_path_point_ = false;
  ChordCheck chord_check_;
};

// Whether a kind uses the path (Curve, Tube).
inline bool uses_path(FixtureKind k) { return k == FixtureKind::Curve || k == FixtureKind::Tube; }

}  // namespace vf
