#pragma once
// The passivity property and random cases that try to break it, shared by
// the seeded CppUTest suite (tests/core/test_passivity.cpp) and the libFuzzer
// harness (tests/fuzz/fuzz_passivity.cpp).
//
// The property (docs/fuzzing.md, "Passivity"): outside the autonomous
// snap-to schemes (Mode::SnapVelocity, Mode::SnapAcceleration), the velocity
// a tick commands never opposes the force the fixture was given:
//   v . f >= -kPassivityTolerance |f| (|v| + c k_f |f|),
// v finite, and |v| <= v_max (1 + kPassivityTolerance) when v_max is finite.
// v is StateRecord::v_command_mps, the command the servo is given (after the
// fixture, the scaling, the command gate or a safe command); f is
// StateRecord::sensed.f_n, the tared, low-pass filtered force in the base
// frame that the fixture's eq. (6) used, not the raw push on the handle
// (the filter lags a push that reverses; the law can only answer what it
// sees). v_max is the fixture's v_max after the tick (a ramp's current
// value).
//
// A case: a random task upload (every wire kind, 1 to 8 segments, random
// vertices), a random vision mode, Start, then ticks with random pushes
// and tool motion, random ParamSets and TrackerMeasurements in between.
// Each upload or ParamSet is either Nacked or its ticks must keep the
// property. Parameters are drawn inside their documented ranges, except in
// an "edgy" case, where some are replaced by values outside them (negative,
// zero, huge, c_tau = 7 ...) to check that those are refused.
#include "vf/parameters.hpp"
#include "vf/link/host_link.hpp"
#include "vf/link/wire_requests.hpp"

#include "fakes/fake_encoders.hpp"
#include "fakes/fake_force_adc.hpp"
#include "fakes/fake_motor_pwm.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace vf_test {

constexpr float kPassivityTolerance = 1e-5F;

// What broke in one tick, or ok.
struct TickVerdict {
  const char* broken = nullptr;  // "not finite", "above v_max", "opposes the force"
  float v_dot_f = 0;
  float limit = 0;
  bool ok() const { return broken == nullptr; }
};

inline bool autonomous(vf::Mode m) { return m == vf::Mode::SnapVelocity || m == vf::Mode::SnapAcceleration; }

// c_k_f: the admittance c times the scaling gain k_f of the tick, so that
// c_k_f |f| is the size of the terms eq. (6) adds up: a command that is
// itself rounding noise (a push almost orthogonal to a hard fixture's
// preferred directions) has v . f of order eps c k_f |f|^2, whatever |v|.
inline TickVerdict check_tick(const vf::Vec3& v, const vf::Vec3& f, vf::Real v_max, vf::Mode mode,
                              vf::Real c_k_f) {
  TickVerdict t;
  if (!vf::is_finite(v)) {
    t.broken = "not finite";
    return t;
  }
  const float speed = std::sqrt(v.squaredNorm());
  if (vf::is_finite(v_max) && speed > v_max * (1 + kPassivityTolerance)) {
    t.broken = "above v_max";
    t.v_dot_f = speed;
    t.limit = v_max;
    return t;
  }
  if (autonomous(mode)) return t;
  t.v_dot_f = v.dot(f);
  const float force = std::sqrt(f.squaredNorm());
  t.limit = -kPassivityTolerance * force * (speed + std::fabs(c_k_f) * force);
  if (t.v_dot_f < t.limit) t.broken = "opposes the force";
  return t;
}

// Draws from any source of 32-bit words: a fuzzer's bytes or a seeded Rng.
template <class Source>
class Draw {
 public:
  explicit Draw(Source& s) : source_(s) {}
  std::uint32_t bits() { return source_.bits(); }
  float unit() { return static_cast<float>(bits() >> 8) * (1.0F / 16777216.0F); }  // [0, 1)
  float in(float lo, float hi) { return lo + (hi - lo) * unit(); }
  std::uint32_t pick(std::uint32_t n) { return bits() % n; }
  bool percent(std::uint32_t p) { return pick(100) < p; }
  vf::Vec3 vec3(float half_width) {
    vf::Vec3 v;
    v.x() = in(-half_width, half_width);
    v.y() = in(-half_width, half_width);
    v.z() = in(-half_width, half_width);
    return v;
  }

 private:
  Source& source_;
};

// A parameter draw: inside [lo, hi], or, in an edgy case, now and then a
// value outside the documented ranges. Records the fields it made edgy.
template <class Source>
class ParamDraw {
 public:
  ParamDraw(Draw<Source>& d, bool edgy) : d_(d), edgy_(edgy) {}
  float operator()(const char* field, float lo, float hi) {
    if (edgy_ && d_.percent(12)) {
      static const float kEdges[] = {-1e-3F, -1.0F, -3.0F, 0.0F, 7.0F, 1e17F, -1e17F, 1e-30F, 1e30F};
      const float e = kEdges[d_.pick(sizeof kEdges / sizeof kEdges[0])];
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s=%g ", field, static_cast<double>(e));
      edges += buf;
      return e;
    }
    return d_.in(lo, hi);
  }
  // 0 with probability p_zero percent, else in [lo, hi].
  float or_zero(const char* field, std::uint32_t p_zero, float lo, float hi) {
    return d_.percent(p_zero) ? 0.0F : (*this)(field, lo, hi);
  }
  std::string edges;  // "field=value " for every out-of-range draw

 private:
  Draw<Source>& d_;
  bool edgy_;
};

struct CaseResult {
  bool uploaded = false;      // every part Acked
  bool started = false;
  std::uint32_t ticks_checked = 0;
  std::uint32_t ticks_running = 0;
  std::uint32_t mode_ticks[static_cast<int>(vf::Mode::Invalid) + 1] = {};  // running ticks per mode
  bool broken = false;
  std::string what;           // the violation, with the case's history
  std::string edges;          // the out-of-range draws of the case
};

struct PassivityRig {
  vf::PathBuffer<256> path;
  vf::ClosestPointTrackerBuffer<256> tracker;
  vf::runtime::Controller controller{path, tracker};
  vf::runtime::HostLink link{controller, path};  // the wire's requests, without the framing
  FakeEncoders encoders;
  FakeForceAdc force;
  FakeMotorPwm motors;
  std::uint64_t now_us = 0;
};

namespace detail {

inline const char* wire_kind_name(std::uint8_t k) {
  static const char* kNames[] = {"none", "target", "curve", "plane", "tube", "cone"};
  return k < 6 ? kNames[k] : "bad-kind";
}

template <class Source>
vf::protocol::WireSegment draw_segment(Draw<Source>& d, ParamDraw<Source>& p, std::uint8_t index,
                                       bool single, const vf::Vec3& near, float path_length_m) {
  using namespace vf::protocol;
  WireSegment s;
  s.index = index;
  // Single: any wire kind (and now and then one the wire does not have);
  // a task segment: target, curve, plane, tube or cone.
  s.kind = static_cast<std::uint8_t>(single ? d.pick(6) : 1 + d.pick(5));
  if (d.percent(1)) s.kind = 6;
  s.advance = static_cast<std::uint8_t>(d.pick(4));
  s.flags = static_cast<std::uint8_t>(d.pick(4));
  s.scheme = static_cast<std::uint8_t>(d.pick(4));
  s.shape_n = static_cast<std::uint8_t>(1 + d.pick(4));
  s.smoothing_samples = static_cast<std::uint16_t>(d.pick(11));
  const std::uint32_t hardness = d.pick(10);
  s.c_tau = hardness < 4 ? 0.0F : hardness < 5 ? 1.0F : p("c_tau", 0.0F, 1.0F);
  s.k_d = p("k_d", 0.0F, 3000.0F);
  // Near the start now and then, so that the tool reaches S(rho) and x_t.
  const vf::Vec3 target = near + d.vec3(d.percent(40) ? 0.002F : 0.01F);
  for (int i = 0; i < 3; ++i) s.target[i] = target(i);
  const std::uint8_t kind = s.kind;
  if (kind == static_cast<std::uint8_t>(WireFixtureKind::Plane)) {
    const vf::Vec3 point = near + d.vec3(0.002F);
    const vf::Vec3 normal = d.vec3(1.0F);
    for (int i = 0; i < 3; ++i) s.geometry[i] = point(i);
    for (int i = 0; i < 3; ++i) s.geometry[3 + i] = normal(i);
  } else if (kind == static_cast<std::uint8_t>(WireFixtureKind::Tube)) {
    s.geometry[0] = p("tube.radius", 2e-4F, 3e-3F);
    s.geometry[1] = s.geometry[0] * d.in(0.05F, 1.0F);
  } else if (kind == static_cast<std::uint8_t>(WireFixtureKind::Cone)) {
    const vf::Vec3 start = near + d.vec3(0.01F);
    for (int i = 0; i < 3; ++i) s.geometry[i] = start(i);
    s.geometry[3] = p("cone.alpha_deg", 5.0F, 60.0F);
    s.geometry[4] = p("cone.epsilon", 1e-4F, 2e-3F);
  }
  const vf::Vec3 center = near + d.vec3(0.01F);
  for (int i = 0; i < 3; ++i) s.advance_center[i] = center(i);
  s.advance_radius_m = p("switch_radius", 5e-4F, 5e-3F);
  s.advance_s_m = p("switch_s", 0.0F, path_length_m);
  s.sphere_radius_m = p.or_zero("positioning.sphere_radius", 40, 5e-4F, 5e-3F);
  s.k_c = p("positioning.k_c", 1.0F, 10.0F);
  for (int i = 0; i < 3; ++i) s.k_v[i] *= d.in(0.5F, 2.0F);
  for (int i = 0; i < 3; ++i) s.k_p[i] *= d.in(0.5F, 2.0F);
  s.reference_speed_mps = p("positioning.reference_speed", 0.0F, 0.01F);
  s.slow_radius_m = p.or_zero("positioning.slow_radius", 50, 1e-3F, 2e-2F);
  s.slow_floor_mps = p("positioning.slow_floor", 1e-5F, 1e-3F);
  s.tolerance_m = p.or_zero("positioning.tolerance", 50, 1e-6F, 3e-4F);
  return s;
}

// Force codes of the fake ADC (1 mN per code, SensingConfig's default).
inline void set_push(FakeForceAdc& adc, const vf::Vec3& f_n) {
  for (std::size_t i = 0; i < 3; ++i) adc.set_code(i, static_cast<std::int32_t>(f_n(static_cast<int>(i)) * 1000.0F));
}

inline void set_position(FakeEncoders& enc, const vf::Vec3& x_m) {
  for (std::size_t i = 0; i < 3; ++i) {
    const auto counts = static_cast<std::int32_t>(std::lround(static_cast<double>(x_m(static_cast<int>(i))) * 1e6));
    enc.set_count(i, static_cast<std::uint32_t>(counts));
  }
}

inline std::string describe(const char* what, std::uint32_t tick, const vf::runtime::StateRecord& s,
                            const TickVerdict& t, vf::Real v_max) {
  char buf[700];
  const vf::Vec3& v = s.v_command_mps;
  const vf::Vec3& f = s.sensed.f_n;
  std::snprintf(buf, sizeof buf,
                "%s at tick %u: %s (v.f or |v| = %.9g, limit %.9g), mode %s, segment %u, run_state %s, "
                "v = (%.9g, %.9g, %.9g) m/s, f = (%.9g, %.9g, %.9g) N, x = (%.6g, %.6g, %.6g) m, v_max %.9g, "
                "eq. (6) v = (%.9g, %.9g, %.9g), c_tau_eff %.9g, k_f %.9g, e = (%.6g, %.6g, %.6g) m",
                what, tick, t.broken, static_cast<double>(t.v_dot_f), static_cast<double>(t.limit),
                vf::mode_name(s.fixture.mode), s.fixture.task_segment, vf::runtime::run_state_name(s.run_state),
                static_cast<double>(v.x()), static_cast<double>(v.y()), static_cast<double>(v.z()),
                static_cast<double>(f.x()), static_cast<double>(f.y()), static_cast<double>(f.z()),
                static_cast<double>(s.sensed.x_m.x()), static_cast<double>(s.sensed.x_m.y()),
                static_cast<double>(s.sensed.x_m.z()), static_cast<double>(v_max),
                static_cast<double>(s.fixture.v_admittance.x()), static_cast<double>(s.fixture.v_admittance.y()),
                static_cast<double>(s.fixture.v_admittance.z()), static_cast<double>(s.fixture.c_tau_eff),
                static_cast<double>(s.fixture.k_f), static_cast<double>(s.fixture.error.x()),
                static_cast<double>(s.fixture.error.y()), static_cast<double>(s.fixture.error.z()));
  return buf;
}

}  // namespace detail

// One random case on a fresh rig. edgy: false draws every parameter inside
// its range (the class of violations the law itself must rule out); true
// lets some parameters out of range (those must be Nacked).
template <class Source>
CaseResult run_passivity_case(Source& source, bool edgy, std::uint32_t ticks = 300) {
  using namespace vf::protocol;
  namespace rt = vf::runtime;
  CaseResult r;
  Draw<Source> d(source);
  ParamDraw<Source> p(d, edgy);
  PassivityRig rig;
  rt::ControllerConfig config;
  config.sensing.tare_samples = 2;
  config.sensing.force_cutoff_hz = d.in(5.0F, 100.0F);
  config.param_ramp_s = d.percent(30) ? 0.0F : d.in(0.001F, 0.2F);
  if (d.percent(50)) config.safety.vision_safe_mode = vf::safety::VisionSafeMode::IsotropicSlow;
  (void)rig.controller.configure(config);
  std::string history;

  // Before the upload: the vision mode (it cannot change while running).
  const std::uint32_t vision_mode = d.pick(4) == 0 ? 1 + d.pick(2) : 0;
  if (vision_mode != 0) {
    ParamSet m;
    m.count = 1;
    m.entries[0] = {static_cast<std::uint8_t>(ParamId::VisionMode), static_cast<float>(vision_mode)};
    (void)rig.link.handle(m);
    history += vision_mode == 1 ? "vision paper; " : "vision accumulate; ";
  }

  // The path: a random walk of 2 to 40 vertices about a random start.
  vf::Vec3 x = d.vec3(0.02F);
  float vertices[40][3];
  const std::size_t vertex_count = 2 + d.pick(39);
  vf::Vec3 vertex = x + d.vec3(0.002F);
  vf::Vec3 heading = d.vec3(1.0F);
  float path_length_m = 0;
  for (std::size_t i = 0; i < vertex_count; ++i) {
    for (int k = 0; k < 3; ++k) vertices[i][k] = vertex(k);
    heading += d.vec3(0.6F);
    const vf::Vec3 step = vf::unit_or_zero(heading) * d.in(2e-4F, 3e-3F);
    vertex += step;
    path_length_m += std::sqrt(step.squaredNorm());
  }

  // The header and segments.
  WireTaskHeader header;
  header.task_id = static_cast<std::uint16_t>(1 + d.pick(1000));
  header.segment_count = static_cast<std::uint8_t>(d.percent(50) ? 1 : 2 + d.pick(7));
  header.vertex_count = static_cast<std::uint16_t>(vertex_count);
  header.blend_samples = static_cast<std::uint16_t>(d.pick(21));
  header.c = p("c", 1e-4F, 0.01F);
  header.s1 = p("s1", 0.2F, 2.0F);
  header.s2 = d.percent(50) ? 0.0F : p("s2", 0.0F, 50.0F);
  header.kappa = d.percent(50) ? -1.0F : p("kappa", 0.0F, 0.02F);
  header.v_max = d.percent(20) ? -1.0F : p("v_max", 2e-4F, 0.04F);
  WireSegment segments[kMaxTaskSegments];
  char kinds[96] = "";
  for (std::uint8_t i = 0; i < header.segment_count; ++i) {
    segments[i] = detail::draw_segment(d, p, i, header.segment_count == 1, x, path_length_m);
    // Consistent switching now and then, so later segments run.
    if (i + 1 == header.segment_count) segments[i].advance = static_cast<std::uint8_t>(WireAdvance::Never);
    if (i > 0 && segments[i].kind == static_cast<std::uint8_t>(WireFixtureKind::Cone) &&
        segments[i - 1].kind == static_cast<std::uint8_t>(WireFixtureKind::Tube) && d.percent(50)) {
      segments[i].flags |= kConeFromTube;
      segments[i - 1].advance = static_cast<std::uint8_t>(WireAdvance::Sphere);
      segments[i - 1].advance_radius_m = segments[i - 1].geometry[0] * d.in(1.5F, 5.0F);
    }
    std::snprintf(kinds + std::strlen(kinds), sizeof kinds - std::strlen(kinds), "%s%s",
                  i > 0 ? "," : "", detail::wire_kind_name(segments[i].kind));
  }
  {
    char buf[320];
    std::snprintf(buf, sizeof buf, "upload %s, c %g, v_max %g, s2 %g, c_tau[0] %g, k_d[0] %g; ", kinds,
                  static_cast<double>(header.c), static_cast<double>(header.v_max), static_cast<double>(header.s2),
                  static_cast<double>(segments[0].c_tau), static_cast<double>(segments[0].k_d));
    history += buf;
  }
  TaskPlan plan;
  plan.header = header;
  plan.segments = segments;
  plan.vertices = vertices;
  for (std::size_t k = 0; k < task_part_count(plan); ++k) {
    const rt::Reply reply = rig.link.handle(task_part(plan, k));
    if (!reply.ok) {
      r.edges = p.edges;
      // A part refused for one of its values names the field and the
      // segment (docs/protocol.md, field-invalid); the structural reasons
      // (an unknown kind, a vertex, a count) need no field.
      const bool names_field = reply.reason == vf::runtime::Refusal::FieldInvalid &&
                               vf::find_param(vf::detail_key(reply.detail)) != nullptr;
      const bool structural = reply.reason == vf::runtime::Refusal::UnsupportedKind || reply.reason == vf::runtime::Refusal::TaskInvalid;
      if (!names_field && !structural) {
        r.broken = true;
        r.what = std::string("upload part ") + std::to_string(k) + " refused without naming a field: " +
                 vf::protocol::nack_reason_name(static_cast<std::uint8_t>(vf::runtime::nack_reason(reply.reason))) + " detail " +
                 std::to_string(reply.detail) + "; case: " + history;
      }
      return r;  // Nacked: nothing more to check for this upload
    }
  }
  r.uploaded = true;

  detail::set_position(rig.encoders, x);
  if (!rig.controller.command(vf::runtime::RunCommand::Start).ok) {
    r.edges = p.edges;
    return r;
  }
  r.started = true;

  vf::Vec3 push = vf::Vec3::Zero();
  vf::Vec3 drift = vf::Vec3::Zero();
  std::uint32_t push_left = 0;
  std::uint32_t sequence = 1;
  for (std::uint32_t t = 0; t < ticks; ++t) {
    if (push_left == 0) {
      // A new push, held 1 to 60 ticks: sometimes a reversal, sometimes off.
      // Toward the first segment's target now and then, to reach it.
      const std::uint32_t kind = d.pick(10);
      const vf::Vec3 aim = vf::Vec3(segments[0].target[0], segments[0].target[1], segments[0].target[2]) - x;
      const float aim_n = d.in(0.2F, 3.0F);
      const vf::Vec3 wobble = d.vec3(0.3F);
      push = kind == 0   ? vf::Vec3(vf::Vec3::Zero())
             : kind == 1 ? vf::Vec3(-push)
             : kind < 5  ? vf::Vec3(vf::unit_or_zero(aim) * aim_n + wobble)
                         : d.vec3(3.0F);
      push_left = 1 + d.pick(60);
      drift = d.percent(30) ? d.vec3(3e-5F) : vf::Vec3(vf::Vec3::Zero());
    }
    --push_left;
    if (d.percent(1)) {
      ParamSet m;
      m.count = static_cast<std::uint8_t>(1 + d.pick(3));
      char buf[48];
      history += "params";
      for (std::uint8_t i = 0; i < m.count; ++i) {
        const std::uint32_t which = d.pick(8);
        ParamEntry& e = m.entries[i];
        switch (which) {
          case 0: e = {static_cast<std::uint8_t>(ParamId::AdmittanceC), p("c", 1e-4F, 0.01F)}; break;
          case 1: e = {static_cast<std::uint8_t>(ParamId::CTau), d.percent(30) ? 0.0F : p("c_tau", 0.0F, 1.0F)}; break;
          case 2: e = {static_cast<std::uint8_t>(ParamId::KD), p("k_d", 0.0F, 3000.0F)}; break;
          case 3: e = {static_cast<std::uint8_t>(ParamId::ScalingS1), p("s1", 0.2F, 2.0F)}; break;
          case 4: e = {static_cast<std::uint8_t>(ParamId::ScalingS2), p("s2", 0.0F, 50.0F)}; break;
          case 5: e = {static_cast<std::uint8_t>(ParamId::ScalingKappa), p("kappa", 0.0F, 0.02F)}; break;
          case 6: e = {static_cast<std::uint8_t>(ParamId::VMax), d.percent(20) ? -1.0F : p("v_max", 2e-4F, 0.04F)}; break;
          default: e = {static_cast<std::uint8_t>(ParamId::ParamRampS), p("param_ramp_s", 0.0F, 0.2F)}; break;
        }
        std::snprintf(buf, sizeof buf, " %s=%g", param_name(e.param), static_cast<double>(e.value));
        history += buf;
      }
      const rt::Reply reply = rig.link.handle(m);
      history += reply.ok ? " (ack); " : " (nack); ";
    }
    if (vision_mode != 0 && d.percent(4)) {
      TrackerMeasurement m;
      m.sequence = sequence++;
      m.capture_time_us = rig.now_us > 20000 ? rig.now_us - d.pick(20000) : rig.now_us;
      m.frame = static_cast<std::uint8_t>(MeasurementFrame::Base);
      const vf::Vec3 point = x + d.vec3(2e-3F);
      const vf::Vec3 tangent = vf::unit_or_zero(d.vec3(1.0F));
      for (int k = 0; k < 3; ++k) m.point[k] = point(k);
      for (int k = 0; k < 3; ++k) m.tangent[k] = tangent(k);
      (void)rig.link.handle(m, rig.now_us);
    }
    detail::set_push(rig.force, push);
    detail::set_position(rig.encoders, x);
    rig.now_us += 1000;
    rig.controller.tick(rig.encoders, rig.force, rig.motors, rig.now_us);
    const rt::StateRecord& s = rig.controller.state();
    const vf::Real v_max = rig.controller.fixture_config().scaling.v_max;
    const vf::Real c_k_f = rig.controller.fixture_config().admittance.c * s.fixture.k_f;
    const TickVerdict verdict = check_tick(s.v_command_mps, s.sensed.f_n, v_max, s.fixture.mode, c_k_f);
    ++r.ticks_checked;
    if (s.run_state == rt::RunState::Running) {
      ++r.ticks_running;
      ++r.mode_ticks[static_cast<int>(s.fixture.mode)];
    }
    if (!verdict.ok()) {
      r.broken = true;
      r.what = detail::describe("passivity", t, s, verdict, v_max) + "; case: " + history;
      r.edges = p.edges;
      return r;
    }
    // The tool follows the command, with a drift and jitter so that it also
    // leaves tubes and cones (within the encoder-jump limit).
    const vf::Vec3 jitter = d.vec3(3e-6F);
    x += s.v_command_mps * 0.001F + drift + jitter;
  }
  r.edges = p.edges;
  return r;
}

}  // namespace vf_test
