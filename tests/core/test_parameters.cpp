// The parameter table (vf/parameters.hpp) and every entry point of the core
// that takes a parameter: for each row, a value just inside each end of its
// range is accepted and one just outside is refused, naming that row, by
// check_fixture_config, by the config image with runtime::check, by a
// TaskUpload of every kind (single and as each segment of a task), and by
// ParamSet. The host's TOML readers are walked in test_parameters_toml.cpp.
#include "vf/parameters.hpp"
#include "vf/link/config_image.hpp"
#include "vf/link/host_link.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

using namespace vf;
using namespace vf::protocol;
using vf::runtime::ControllerConfig;
using vf::runtime::Reply;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Probe {
  float value;
  bool allowed;
};

// Just inside and just outside each end of a row's range.
std::vector<Probe> probes(const ParamInfo& p) {
  std::vector<Probe> out;
  const float lo = p.min;
  const float hi = p.max;
  if (p.type == ParamType::Integer) {
    out.push_back({lo, true});
    out.push_back({hi, true});
    out.push_back({lo - 1, false});
    out.push_back({hi + 1, false});
    // A fraction, where single precision has one (not near 2^24).
    if (lo + 0.5F != std::floor(lo + 0.5F)) out.push_back({lo + 0.5F, false});
    return out;
  }
  out.push_back({p.min_open ? std::nextafter(lo, hi) : lo, true});
  out.push_back({p.min_open ? lo : std::nextafter(lo, -kInf), false});
  out.push_back({p.max_open ? std::nextafter(hi, lo) : hi, true});
  out.push_back({p.max_open ? hi : std::nextafter(hi, kInf), false});
  return out;
}

std::string what(const ParamInfo& p, const char* entry, const char* kind, int segment, const Probe& probe) {
  char b[200];
  std::snprintf(b, sizeof b, "%s = %.9g (%s) at %s, kind %s, segment %d", p.name, static_cast<double>(probe.value),
                probe.allowed ? "inside" : "outside", entry, kind, segment);
  return b;
}

// ---- Where a key applies ----

enum class Shape : std::uint8_t { Single, Task };
constexpr FixtureKind kKinds[] = {FixtureKind::None, FixtureKind::Target, FixtureKind::Curve,
                                  FixtureKind::Plane, FixtureKind::Tube, FixtureKind::Cone};

bool task_wide(ParamKey k) {
  return k == ParamKey::C || k == ParamKey::S1 || k == ParamKey::S2 || k == ParamKey::Kappa || k == ParamKey::VMax ||
         k == ParamKey::BlendSamples;
}

bool applies(ParamKey k, FixtureKind kind, Shape shape) {
  const bool positioned = kind == FixtureKind::Target || kind == FixtureKind::Cone;
  switch (k) {
    case ParamKey::C:
    case ParamKey::S1:
    case ParamKey::S2:
    case ParamKey::Kappa:
    case ParamKey::VMax:
    case ParamKey::CTau:
    case ParamKey::KD:
    case ParamKey::Target: return true;
    case ParamKey::BlendSamples:
    case ParamKey::SwitchRadius:
    case ParamKey::SwitchCenter: return shape == Shape::Task;
    case ParamKey::SwitchS: return shape == Shape::Task && uses_path(kind);
    case ParamKey::PlanePoint:
    case ParamKey::PlaneNormal: return kind == FixtureKind::Plane;
    case ParamKey::TubeRadius: return kind == FixtureKind::Tube;
    case ParamKey::Epsilon:
    case ParamKey::ShapeN: return kind == FixtureKind::Tube || kind == FixtureKind::Cone;
    case ParamKey::ConeStart:
    case ParamKey::ConeAlphaDeg: return kind == FixtureKind::Cone;
    case ParamKey::SphereRadius:
    case ParamKey::KC:
    case ParamKey::KV:
    case ParamKey::KP:
    case ParamKey::ReferenceSpeed:
    case ParamKey::SlowRadius:
    case ParamKey::SlowFloor:
    case ParamKey::Tolerance:
    case ParamKey::SmoothingSamples: return positioned;
    default: return false;
  }
}

// ---- The configuration side: FixtureConfig and ControllerConfig ----

TaskSegment base_segment(FixtureKind kind) {
  TaskSegment s;
  s.kind = kind;
  s.c_tau = 0.3F;
  s.k_d = 300;
  s.target = Vec3(0.02F, 0, 0);
  return s;
}

FixtureConfig base_fixture(FixtureKind kind, Shape shape, ParamKey probed) {
  FixtureConfig f;
  f.admittance.c = 0.005F;
  f.scaling.v_max = 0.01F;
  if (shape == Shape::Single) {
    const TaskSegment s = base_segment(kind);
    f.kind = kind;
    f.admittance.c_tau = s.c_tau;
    f.k_d = s.k_d;
    f.target = s.target;
    return f;
  }
  f.kind = FixtureKind::Task;
  f.task.count = 2;
  for (std::size_t i = 0; i < 2; ++i) f.task.segments[i] = base_segment(kind);
  Advance& a = f.task.segments[0].advance;
  a.kind = probed == ParamKey::SwitchS ? AdvanceKind::ArcLength : AdvanceKind::Sphere;
  a.radius_m = 0.01F;
  a.s_m = 0.01F;
  return f;
}

// The segment a probe writes to: the fixture itself (as segment -1) or a
// task's segment.
struct Where {
  FixtureConfig& f;
  int segment;
  TaskSegment* seg() { return segment < 0 ? nullptr : &f.task.segments[segment]; }
};

void set_config(Where w, ParamKey k, float v) {
  FixtureConfig& f = w.f;
  TaskSegment* s = w.seg();
  PositioningConfig& pos = s != nullptr ? s->positioning : f.positioning;
  TubeConfig& tube = s != nullptr ? s->tube : f.tube;
  ConeConfig& cone = s != nullptr ? s->cone : f.cone;
  PlaneConfig& plane = s != nullptr ? s->plane : f.plane;
  switch (k) {
    case ParamKey::C: f.admittance.c = v; break;
    case ParamKey::S1: f.scaling.s1 = v; break;
    case ParamKey::S2: f.scaling.s2 = v; break;
    case ParamKey::Kappa: f.scaling.kappa = v; break;
    case ParamKey::VMax: f.scaling.v_max = v; break;
    case ParamKey::BlendSamples: f.task.blend_samples = static_cast<std::uint16_t>(v); break;
    case ParamKey::CTau: (s != nullptr ? s->c_tau : f.admittance.c_tau) = v; break;
    case ParamKey::KD: (s != nullptr ? s->k_d : f.k_d) = v; break;
    case ParamKey::Target: (s != nullptr ? s->target : f.target).x() = v; break;
    case ParamKey::SwitchRadius: s->advance.radius_m = v; break;
    case ParamKey::SwitchCenter: s->advance.center.x() = v; break;
    case ParamKey::SwitchS: s->advance.s_m = v; break;
    case ParamKey::PlanePoint: plane.point.x() = v; break;
    case ParamKey::PlaneNormal: plane.normal.x() = v; break;
    case ParamKey::TubeRadius:
      tube.radius_m = v;
      if (v > 0 && tube.epsilon_m > v) tube.epsilon_m = v;  // keep 0 < epsilon <= r
      break;
    case ParamKey::Epsilon:
      tube.epsilon_m = v;
      cone.epsilon_m = v;
      if (tube.radius_m < v && v <= 1) tube.radius_m = v;
      break;
    case ParamKey::ShapeN:
      tube.n = static_cast<int>(v);
      cone.n = static_cast<int>(v);
      break;
    case ParamKey::ConeStart: cone.start.x() = v; break;
    case ParamKey::ConeAlphaDeg: cone.alpha_deg = v; break;
    case ParamKey::SphereRadius: pos.sphere_radius_m = v; break;
    case ParamKey::KC: pos.k_c = v; break;
    case ParamKey::KV: pos.k_v.x() = v; break;
    case ParamKey::KP: pos.k_p.x() = v; break;
    case ParamKey::ReferenceSpeed: pos.reference_speed_mps = v; break;
    case ParamKey::SlowRadius: pos.slow_radius_m = v; break;
    case ParamKey::SlowFloor: pos.slow_floor_mps = v; break;
    case ParamKey::Tolerance: pos.tolerance_m = v; break;
    case ParamKey::SmoothingSamples: pos.smoothing_samples = static_cast<std::uint16_t>(v); break;
    default: FAIL("no fixture field for this key");
  }
}

// Whether an integer key's probe fits the field it goes into (a negative
// count does not exist in a uint16_t field).
bool representable(ParamKey k, float v) {
  if (k == ParamKey::BlendSamples || k == ParamKey::SmoothingSamples) return v >= 0 && v <= 65535 && v == std::floor(v);
  if (k == ParamKey::ShapeN) return v >= 0 && v <= 255 && v == std::floor(v);
  return true;
}

// The controller-wide rows, in ControllerConfig.
float* controller_field(ControllerConfig& c, ParamKey k) {
  switch (k) {
    case ParamKey::RateHz: return &c.rate_hz;
    case ParamKey::ForceCutoffHz: return &c.sensing.force_cutoff_hz;
    case ParamKey::VelocityCutoffHz: return &c.sensing.velocity_cutoff_hz;
    case ParamKey::VisionTimeoutS: return &c.vision_timeout_s;
    case ParamKey::ParamRampS: return &c.param_ramp_s;
    case ParamKey::AccumulateSpacingM: return &c.accumulate_spacing_m;
    case ParamKey::MaxFollowingErrorM: return &c.servo.max_following_error_m;
    case ParamKey::ServoKp: return &c.servo.gains.k_p.x();
    case ParamKey::ServoKv: return &c.servo.gains.k_v.x();
    case ParamKey::MaxShiftM: return &c.vision_prediction.max_shift_m;
    case ParamKey::LeadTimeS: return &c.vision_prediction.lead_time_s;
    case ParamKey::CurvatureMinBaselineM: return &c.vision_prediction.curvature_min_baseline_m;
    case ParamKey::CurvatureSmoothing: return &c.vision_prediction.curvature_smoothing;
    case ParamKey::MaxCurvaturePerM: return &c.vision_prediction.max_curvature_per_m;
    default: return nullptr;
  }
}

// Sets a controller-wide row's field of ControllerConfig to v (a vector
// row's x, a per-axis row's axis 0), and its partners in a relation to the
// end of their ranges that leaves the probed value alone to decide. False
// when the row is not such a field, or v does not fit the field's type.
bool set_controller(ControllerConfig& c, ParamKey k, float v) {
  if (float* field = controller_field(c, k)) {
    *field = v;
    return true;
  }
  const auto fits = [v](double lo, double hi) {
    return static_cast<double>(v) >= lo && static_cast<double>(v) <= hi && v == std::floor(v);
  };
  vf::safety::SafetyConfig& s = c.safety;
  const float code_min = param_info(ParamKey::ForceCodeMin).min;
  const float code_max = param_info(ParamKey::ForceCodeMax).max;
  switch (k) {
    case ParamKey::TelemetryDecimation:
      if (!fits(0, 65535)) return false;
      c.telemetry_decimation = static_cast<std::uint16_t>(v);
      return true;
    case ParamKey::FixtureRateDivisor:
      if (!fits(0, 65535)) return false;
      c.fixture_rate_divisor = static_cast<std::uint16_t>(v);
      return true;
    case ParamKey::CountsPerM: c.sensing.axis[0].counts_per_m = v; return true;
    case ParamKey::ForceChannels:
      if (!fits(0, 255)) return false;
      c.sensing.force_channels = static_cast<std::uint8_t>(v);
      // The columns beyond the channels must be zero.
      c.sensing.calibration.setZero();
      for (int i = 0; i < 6 && i < static_cast<int>(v) && i < 8; ++i) c.sensing.calibration(i, i) = 0.001F;
      return true;
    case ParamKey::TareSamples:
      if (!fits(0, 65535)) return false;
      c.sensing.tare_samples = static_cast<std::uint16_t>(v);
      return true;
    case ParamKey::NewtonsPerDuty: c.servo.newtons_per_duty.x() = v; return true;
    case ParamKey::DutyLimit: c.servo.duty_limit = v; return true;
    case ParamKey::ForceCodeMin:
    case ParamKey::ForceCodeMax:
    case ParamKey::ForceRailMarginCodes:
      if (!fits(-2147483648.0, 2147483647.0)) return false;
      s.force_code_min = static_cast<std::int32_t>(code_min);
      s.force_code_max = static_cast<std::int32_t>(code_max);
      s.force_rail_margin_codes = 0;
      (k == ParamKey::ForceCodeMin   ? s.force_code_min
       : k == ParamKey::ForceCodeMax ? s.force_code_max
                                     : s.force_rail_margin_codes) = static_cast<std::int32_t>(v);
      return true;
    case ParamKey::ForceStuckS: s.force_stuck_s = v; return true;
    case ParamKey::MaxJointSpeedMps: s.max_joint_speed_mps = v; return true;
    case ParamKey::EncoderJumpMarginM: s.encoder_jump_margin_m = v; return true;
    case ParamKey::FollowingErrorLimitM: s.following_error_limit_m = v; return true;
    case ParamKey::FollowingErrorTimeS: s.following_error_time_s = v; return true;
    case ParamKey::OverrunFactor: s.overrun_factor = v; return true;
    case ParamKey::WorkspaceMinM:
      s.workspace_max_m.setConstant(param_info(ParamKey::WorkspaceMaxM).max);
      s.workspace_min_m.x() = v;
      return true;
    case ParamKey::WorkspaceMaxM:
      s.workspace_min_m.setConstant(param_info(ParamKey::WorkspaceMinM).min);
      s.workspace_max_m.x() = v;
      return true;
    case ParamKey::MaxVelocityMps:
      s.slow_speed_mps = param_info(ParamKey::SlowSpeedMps).min;
      s.max_velocity_mps = v;
      return true;
    case ParamKey::SlowSpeedMps:
      s.max_velocity_mps = param_info(ParamKey::MaxVelocityMps).max;
      s.slow_speed_mps = v;
      return true;
    case ParamKey::MaxAccelerationMps2: s.max_acceleration_mps2 = v; return true;
    case ParamKey::VisionStaleFrames:
      if (!fits(0, 255)) return false;
      s.vision_stale_frames = static_cast<std::uint8_t>(v);
      return true;
    case ParamKey::BucketLimit: s.bucket_limit = v; return true;
    case ParamKey::BucketLeakPerS: s.bucket_leak_per_s = v; return true;
    case ParamKey::HostSilenceS: s.host_silence_s = v; return true;
    case ParamKey::StallTimeS: c.progress.stall_time_s = v; return true;
    case ParamKey::MinProgressM: c.progress.min_progress_m = v; return true;
    default: return false;
  }
}

bool names(const char* field, const ParamInfo& p) {
  if (field == nullptr) return false;
  const std::size_t n = std::strlen(field);
  const std::size_t m = std::strlen(p.name);
  // "servo.k_p" names the ParamSet's "k_p".
  return n >= m && std::strcmp(field + n - m, p.name) == 0 && (n == m || field[n - m - 1] == '.');
}

// Through the config image: encode, decode, check.
vf::ConfigError through_image(const ControllerConfig& c) {
  static std::uint8_t image[vf::runtime::kMaxConfigImage];
  const std::size_t n = vf::runtime::encode_config(c, image, sizeof image);
  CHECK_TRUE(n > 0);
  ControllerConfig back;
  CHECK_TRUE(vf::runtime::decode_config(image, n, back));
  return vf::runtime::check(back);
}

// ---- The wire side: TaskUpload and ParamSet ----

struct Rig {
  PathBuffer<64> path;
  ClosestPointTrackerBuffer<64> tracker;
  vf::runtime::Controller controller{path, tracker};
  vf::runtime::HostLink link{controller, path};  // the wire's requests, without the framing
};

Rig& rig() {
  static Rig r;
  CHECK_TRUE(r.controller.configure(ControllerConfig()).ok());
  return r;
}

WireFixtureKind wire_kind(FixtureKind k) {
  switch (k) {
    case FixtureKind::Target: return WireFixtureKind::Target;
    case FixtureKind::Curve: return WireFixtureKind::Curve;
    case FixtureKind::Plane: return WireFixtureKind::Plane;
    case FixtureKind::Tube: return WireFixtureKind::Tube;
    case FixtureKind::Cone: return WireFixtureKind::Cone;
    default: return WireFixtureKind::None;
  }
}

struct WireTask {
  WireTaskHeader header;
  WireSegment segments[2];
  float vertices[40][3] = {};
};

WireTask base_wire(FixtureKind kind, Shape shape, ParamKey probed) {
  WireTask t;
  t.header.task_id = 3;
  t.header.segment_count = shape == Shape::Single ? 1 : 2;
  t.header.vertex_count = 40;
  t.header.c = 0.005F;
  t.header.v_max = 0.01F;
  for (std::uint8_t i = 0; i < 2; ++i) {
    WireSegment& s = t.segments[i];
    s.index = i;
    s.kind = static_cast<std::uint8_t>(wire_kind(kind));
    s.c_tau = 0.3F;
    s.k_d = 300;
    s.target[0] = 0.02F;
    if (kind == FixtureKind::Tube) {
      s.geometry[0] = 0.0017F;
      s.geometry[1] = 0.000425F;
    }
    if (kind == FixtureKind::Cone) {
      s.geometry[3] = 8.13F;
      s.geometry[4] = 0.0005F;
    }
    if (kind == FixtureKind::Plane) s.geometry[5] = 1;  // normal z
  }
  if (shape == Shape::Task) {
    WireSegment& s = t.segments[0];
    s.advance = static_cast<std::uint8_t>(probed == ParamKey::SwitchS ? WireAdvance::ArcLength : WireAdvance::Sphere);
    s.advance_radius_m = 0.01F;
    s.advance_s_m = 0.01F;
  }
  for (std::size_t i = 0; i < 40; ++i) t.vertices[i][0] = 0.001F * static_cast<float>(i);
  return t;
}

void set_wire(WireTask& t, int segment, FixtureKind kind, ParamKey k, float v) {
  WireTaskHeader& h = t.header;
  WireSegment& s = t.segments[segment < 0 ? 0 : segment];
  switch (k) {
    case ParamKey::C: h.c = v; break;
    case ParamKey::S1: h.s1 = v; break;
    case ParamKey::S2: h.s2 = v; break;
    case ParamKey::Kappa: h.kappa = v; break;
    case ParamKey::VMax: h.v_max = v; break;
    case ParamKey::BlendSamples: h.blend_samples = static_cast<std::uint16_t>(v); break;
    case ParamKey::CTau: s.c_tau = v; break;
    case ParamKey::KD: s.k_d = v; break;
    case ParamKey::Target: s.target[0] = v; break;
    case ParamKey::SwitchRadius: s.advance_radius_m = v; break;
    case ParamKey::SwitchCenter: s.advance_center[0] = v; break;
    case ParamKey::SwitchS: s.advance_s_m = v; break;
    case ParamKey::PlanePoint: s.geometry[0] = v; break;
    case ParamKey::PlaneNormal: s.geometry[3] = v; break;
    case ParamKey::TubeRadius:
      s.geometry[0] = v;
      if (v > 0 && s.geometry[1] > v) s.geometry[1] = v;
      break;
    case ParamKey::Epsilon:
      if (kind == FixtureKind::Tube) {
        s.geometry[1] = v;
        if (s.geometry[0] < v && v <= 1) s.geometry[0] = v;
      } else {
        s.geometry[4] = v;
      }
      break;
    case ParamKey::ShapeN: s.shape_n = static_cast<std::uint8_t>(v); break;
    case ParamKey::ConeStart: s.geometry[0] = v; break;
    case ParamKey::ConeAlphaDeg: s.geometry[3] = v; break;
    case ParamKey::SphereRadius: s.sphere_radius_m = v; break;
    case ParamKey::KC: s.k_c = v; break;
    case ParamKey::KV: s.k_v[0] = v; break;
    case ParamKey::KP: s.k_p[0] = v; break;
    case ParamKey::ReferenceSpeed: s.reference_speed_mps = v; break;
    case ParamKey::SlowRadius: s.slow_radius_m = v; break;
    case ParamKey::SlowFloor: s.slow_floor_mps = v; break;
    case ParamKey::Tolerance: s.tolerance_m = v; break;
    case ParamKey::SmoothingSamples: s.smoothing_samples = static_cast<std::uint16_t>(v); break;
    default: FAIL("no wire field for this key");
  }
}

// Every part in order; the first refusal, or the Commit's ack.
Reply upload(vf::runtime::HostLink& c, const WireTask& t) {
  TaskPlan plan;
  plan.header = t.header;
  plan.segments = t.segments;
  plan.vertices = t.vertices;
  Reply r = Reply::ack();
  for (std::size_t k = 0; k < task_part_count(plan) && r.ok; ++k) r = c.handle(task_part(plan, k));
  return r;
}

const char* kind_text(FixtureKind k, Shape shape) { return shape == Shape::Task ? "task of" : fixture_kind_name(k); }

}  // namespace

TEST_GROUP(Parameters){};

TEST(Parameters, testThatEveryRowHasAUniqueNameAndItsRangeTextMatchesItsNumbers) {
  CHECK_TRUE(param_count() > 40);
  for (std::size_t i = 0; i < param_count(); ++i) {
    const ParamInfo& p = param_at(i);
    CHECK_TRUE(find_param(static_cast<std::uint8_t>(p.key)) == &p);
    CHECK_TRUE_TEXT(find_param(p.name) == &p, p.name);
    CHECK_TEXT(std::strlen(p.unit) > 0 || p.type == ParamType::Structure, p.name);
    if (p.type == ParamType::Structure) continue;
    // "(lo, hi]": the brackets are the open flags, the numbers min and max.
    const char* r = p.range;
    CHECK_EQUAL_TEXT(p.min_open ? '(' : '[', r[0], p.name);
    char* end = nullptr;
    CHECK_EQUAL_TEXT(p.min, static_cast<float>(std::strtod(r + 1, &end)), p.name);
    CHECK_TEXT(end[0] == ',' && end[1] == ' ', p.name);
    CHECK_EQUAL_TEXT(p.max, static_cast<float>(std::strtod(end + 2, &end)), p.name);
    CHECK_EQUAL_TEXT(p.max_open ? ')' : ']', end[0], p.name);
    CHECK_TEXT(p.min < p.max, p.name);
    CHECK_TEXT(std::strstr(p.problem, p.range) != nullptr, p.name);
    CHECK_TEXT(std::strcmp(p.unit, "1") == 0 || std::strstr(p.problem, p.unit) != nullptr, p.name);
    CHECK_EQUAL_TEXT(p.live != Live::NotSettable, static_cast<unsigned>(p.key) < 32, p.name);
  }
  // Every ParamSet id of the wire has its row.
  for (std::uint8_t id = 1; id <= static_cast<std::uint8_t>(ParamId::MaxFollowingErrorM); ++id) {
    CHECK_TRUE(settable_param(id) != nullptr);
  }
  CHECK_TRUE(settable_param(static_cast<std::uint8_t>(ParamKey::Target)) == nullptr);
  CHECK_TRUE(settable_param(0) == nullptr);
}

TEST(Parameters, testThatEveryFixtureRangeIsEnforcedAlikeByTheCheckTheConfigImageAndTheTaskUpload) {
  std::size_t probed = 0;
  for (std::size_t i = 0; i < param_count(); ++i) {
    const ParamInfo& p = param_at(i);
    if (p.type == ParamType::Structure) continue;
    for (const Shape shape : {Shape::Single, Shape::Task}) {
      for (const FixtureKind kind : kKinds) {
        if (shape == Shape::Task && kind == FixtureKind::None) continue;  // not a segment kind
        if (!applies(p.key, kind, shape)) continue;
        const int first = task_wide(p.key) || shape == Shape::Single ? -1 : 0;
        const int last = task_wide(p.key) || shape == Shape::Single ? -1 : (p.key == ParamKey::SwitchRadius ||
                                                                                    p.key == ParamKey::SwitchS
                                                                                ? 0
                                                                                : 1);
        for (int segment = first; segment <= last; ++segment) {
          for (const Probe& probe : probes(p)) {
            if (!representable(p.key, probe.value)) continue;
            // check_fixture_config.
            FixtureConfig f = base_fixture(kind, shape, p.key);
            set_config(Where{f, segment}, p.key, probe.value);
            const ConfigProblem problem = check_fixture_config(f);
            std::string text = what(p, "check_fixture_config", kind_text(kind, shape), segment, probe);
            if (probe.allowed) {
              CHECK_TRUE_TEXT(problem.ok(), (text + ": " + (problem.ok() ? "" : problem.key)).c_str());
            } else {
              CHECK_TRUE_TEXT(!problem.ok() && problem.field == p.key && problem.out_of_range, text.c_str());
              STRCMP_EQUAL_TEXT(p.name, problem.key, text.c_str());
              CHECK_EQUAL_TEXT(segment, problem.segment, text.c_str());
            }
            // The config image, then runtime::check.
            ControllerConfig c;
            c.fixture = f;
            const vf::ConfigError e = through_image(c);
            text = what(p, "config image", kind_text(kind, shape), segment, probe);
            CHECK_EQUAL_TEXT(probe.allowed, e.ok(), (text + ": " + (e.ok() ? "" : e.field)).c_str());
            if (!probe.allowed) CHECK_TEXT(names(e.field, p), text.c_str());
            // The TaskUpload, part by part through the controller. On the wire
            // a negative kappa or v_max means infinity.
            if (p.type == ParamType::RealOrInfinity && probe.value < 0) continue;
            WireTask t = base_wire(kind, shape, p.key);
            set_wire(t, segment, kind, p.key, probe.value);
            const Reply r = upload(rig().link, t);
            text = what(p, "TaskUpload", kind_text(kind, shape), segment, probe);
            if (probe.allowed) {
              CHECK_TRUE_TEXT(r.ok, (text + ": nack " + nack_reason_name(static_cast<std::uint8_t>(r.reason)) + " " +
                                     std::to_string(r.detail))
                                        .c_str());
            } else {
              CHECK_FALSE_TEXT(r.ok, text.c_str());
              CHECK_EQUAL_TEXT(static_cast<int>(NackReason::FieldInvalid), static_cast<int>(r.reason), text.c_str());
              // The wire names a one-segment task's own keys as segment 0.
              const int wire_segment = task_wide(p.key) ? -1 : (segment < 0 ? 0 : segment);
              CHECK_EQUAL_TEXT(field_detail(wire_segment, p.key), r.detail, text.c_str());
            }
            ++probed;
          }
        }
      }
    }
  }
  CHECK_TRUE(probed > 300);
}

TEST(Parameters, testThatEveryControllerRangeIsEnforcedAlikeByTheConfigImageAndParamSet) {
  std::size_t probed = 0;
  for (std::size_t i = 0; i < param_count(); ++i) {
    const ParamInfo& p = param_at(i);
    if (p.type == ParamType::Structure) continue;
    for (const Probe& probe : probes(p)) {
      const bool wire_infinity = p.type == ParamType::RealOrInfinity && probe.value < 0;
      // The config image and runtime::check, where the row is a field of it.
      ControllerConfig c;
      if (set_controller(c, p.key, probe.value)) {
        const vf::ConfigError e = through_image(c);
        const std::string text = what(p, "config image", "-", -1, probe);
        CHECK_EQUAL_TEXT(probe.allowed, e.ok(), (text + ": " + (e.ok() ? "" : e.field)).c_str());
        if (!probe.allowed) {
          CHECK_TEXT(names(e.field, p), (text + ": " + e.field).c_str());
          // A per-axis field names axis 0, where the probe is.
          const bool per_axis = p.type == ParamType::Vector || p.key == ParamKey::CountsPerM ||
                                p.key == ParamKey::ServoKp || p.key == ParamKey::ServoKv;
          CHECK_EQUAL_TEXT(per_axis ? 0 : -1, e.index, text.c_str());
        }
        ++probed;
      }
      // ParamSet.
      if (p.live == Live::NotSettable || wire_infinity) continue;
      ParamSet m;
      m.count = 1;
      m.entries[0] = {static_cast<std::uint8_t>(p.key), probe.value};
      const Reply r = rig().link.handle(m);
      const std::string text = what(p, "ParamSet", "-", -1, probe);
      CHECK_EQUAL_TEXT(probe.allowed, r.ok, text.c_str());
      if (!probe.allowed) {
        CHECK_EQUAL_TEXT(static_cast<int>(NackReason::OutOfRange), static_cast<int>(r.reason), text.c_str());
        CHECK_EQUAL_TEXT(0, r.detail, text.c_str());  // the entry, whose id names the row
      }
    }
  }
  CHECK_TRUE(probed > 100);
}

TEST(Parameters, testThatEveryControllerRowIsAFieldTheConfigImageCarries) {
  // A row of the controller, sensing, servo or supervisor with no field
  // here would be walked by nothing above.
  for (std::size_t i = 0; i < param_count(); ++i) {
    const ParamInfo& p = param_at(i);
    const unsigned id = static_cast<unsigned>(p.key);
    if (id < 64 || p.type == ParamType::Structure || p.key == ParamKey::VisionSafeMode) continue;
    ControllerConfig c;
    CHECK_TEXT(set_controller(c, p.key, p.max_open ? std::nextafter(p.max, p.min) : p.max), p.name);
  }
}

TEST(Parameters, testThatTheVisionSafeModeIsCheckedThroughItsRow) {
  // The config image refuses an unknown enumerator at decoding; check()
  // refuses it for a configuration made in code.
  ControllerConfig c;
  c.safety.vision_safe_mode = vf::safety::VisionSafeMode::IsotropicSlow;
  CHECK_TRUE(through_image(c).ok());
  c.safety.vision_safe_mode = static_cast<vf::safety::VisionSafeMode>(2);
  const vf::ConfigError e = vf::runtime::check(c);
  STRCMP_EQUAL("safety.vision_safe_mode", e.field);
  STRCMP_EQUAL(param_info(ParamKey::VisionSafeMode).problem, e.problem);
  static std::uint8_t image[vf::runtime::kMaxConfigImage];
  const std::size_t n = vf::runtime::encode_config(c, image, sizeof image);
  ControllerConfig back;
  CHECK_FALSE(n > 0 && vf::runtime::decode_config(image, n, back));
}

TEST(Parameters, testThatTheControlPeriodIsCheckedThroughItsRow) {
  FixtureConfig f;
  f.control_period_s = 0;
  STRCMP_EQUAL("positioning.control_period", check_fixture_config(f).key);
  f.control_period_s = 10;
  CHECK_TRUE(check_fixture_config(f).ok());
}

TEST(Parameters, testThatALiveRuleIsTheTablesWhileRunning) {
  CHECK_TRUE(param_info(ParamKey::VisionMode).live == Live::WhileStopped);
  CHECK_TRUE(param_info(ParamKey::KD).live == Live::StatelessFixture);
  CHECK_TRUE(param_info(ParamKey::C).live == Live::Always);
  CHECK_TRUE(param_info(ParamKey::TubeRadius).live == Live::NotSettable);
}

TEST(Parameters, testThatANegativeAdmittanceUploadOfKindNoneIsNackedNamingC) {
  // vflink upload --kind none --c -0.001 --start: refused at Begin, so the
  // robot never commands against the push.
  Rig& r = rig();
  WireTask t = base_wire(FixtureKind::None, Shape::Single, ParamKey::C);
  t.header.c = -0.001F;
  const Reply reply = upload(r.link, t);
  CHECK_FALSE(reply.ok);
  CHECK_EQUAL(static_cast<int>(NackReason::FieldInvalid), static_cast<int>(reply.reason));
  CHECK_EQUAL(-1, detail_segment(reply.detail));
  CHECK_EQUAL(static_cast<unsigned>(ParamKey::C), detail_key(reply.detail));
  char text[96];
  describe_field_detail(reply.detail, text, sizeof text);
  STRCMP_EQUAL("c: must be in (0, 10] (m/s)/N", text);
  // No task is ready: Start is refused.
  CHECK_EQUAL(static_cast<int>(NackReason::NoTask),
              static_cast<int>(r.controller.command(vf::runtime::RunCommand::Start).reason));
}

TEST(Parameters, testThatASegmentFieldIsNackedAtItsSegmentPart) {
  Rig& r = rig();
  WireTask t = base_wire(FixtureKind::Curve, Shape::Task, ParamKey::CTau);
  t.segments[1].c_tau = 7;
  TaskPlan plan;
  plan.header = t.header;
  plan.segments = t.segments;
  plan.vertices = t.vertices;
  CHECK_TRUE(r.link.handle(task_part(plan, 0)).ok);  // Begin
  CHECK_TRUE(r.link.handle(task_part(plan, 1)).ok);  // segment 0
  const Reply reply = r.link.handle(task_part(plan, 2));
  CHECK_EQUAL(static_cast<int>(NackReason::FieldInvalid), static_cast<int>(reply.reason));
  char text[96];
  describe_field_detail(reply.detail, text, sizeof text);
  STRCMP_EQUAL("segment 1, c_tau: must be in [0, 1]", text);
}

TEST(Parameters, testThatAValueTooLargeToComputeWithIsNackedNamingItsFieldUsedOrNot) {
  // A curve that never switches does not use switch_s, and has no geometry;
  // such values are still refused by name, and the non-finite fault latches.
  struct Case {
    ParamKey key;
    const char* text;
  };
  const Case cases[] = {{ParamKey::SwitchS, "segment 0, switch_s: "}, {ParamKey::Geometry, "segment 0, geometry: "},
                        {ParamKey::C, "c: "}};
  // A rig of its own per case: the fault stays latched.
  static Rig rigs[sizeof cases / sizeof cases[0]];
  for (std::size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    const Case& c = cases[i];
    Rig& r = rigs[i];
    WireTask t = base_wire(FixtureKind::Curve, Shape::Single, ParamKey::CTau);
    if (c.key == ParamKey::SwitchS) t.segments[0].advance_s_m = 1e30F;
    if (c.key == ParamKey::Geometry) t.segments[0].geometry[4] = std::numeric_limits<float>::quiet_NaN();
    if (c.key == ParamKey::C) t.header.c = std::numeric_limits<float>::infinity();
    const Reply reply = upload(r.link, t);
    CHECK_EQUAL_TEXT(static_cast<int>(NackReason::FieldInvalid), static_cast<int>(reply.reason), c.text);
    CHECK_EQUAL_TEXT(static_cast<unsigned>(c.key), detail_key(reply.detail), c.text);
    char text[96];
    describe_field_detail(reply.detail, text, sizeof text);
    CHECK_TRUE_TEXT(std::strncmp(text, c.text, std::strlen(c.text)) == 0, text);
    CHECK_TRUE_TEXT((r.controller.faults().latched() & vf::runtime::kFaultNonFinite) != 0,
                    c.text);
  }
}

TEST(Parameters, testThatAConflictBetweenKeysIsNackedWithTheRelationFlag) {
  Rig& r = rig();
  WireTask t = base_wire(FixtureKind::Tube, Shape::Single, ParamKey::Epsilon);
  t.segments[0].geometry[1] = 0.002F;  // epsilon > r = 1.7 mm
  const Reply reply = upload(r.link, t);
  CHECK_EQUAL(static_cast<int>(NackReason::FieldInvalid), static_cast<int>(reply.reason));
  CHECK_EQUAL(field_detail(0, ParamKey::Epsilon, true), reply.detail);
  char text[96];
  describe_field_detail(reply.detail, text, sizeof text);
  STRCMP_EQUAL("segment 0, epsilon: conflicts with another key", text);
  describe_field_detail(field_detail(-1, static_cast<ParamKey>(200)), text, sizeof text);
  STRCMP_EQUAL("field 200", text);
  describe_field_detail(field_detail(3, ParamKey::C), text, 8);
  STRCMP_EQUAL("segment", text);  // cut at the capacity
}

TEST(Parameters, testThatANegativeKappaOrVMaxOnTheWireIsInfinity) {
  Rig& r = rig();
  for (const ParamKey k : {ParamKey::Kappa, ParamKey::VMax}) {
    ParamSet m;
    m.count = 1;
    m.entries[0] = {static_cast<std::uint8_t>(k), -1};
    CHECK_TRUE(r.link.handle(m).ok);
  }
  CHECK_EQUAL(kInf, r.controller.fixture_config().scaling.kappa);
  CHECK_EQUAL(kInf, r.controller.fixture_config().scaling.v_max);
  WireTask t = base_wire(FixtureKind::Curve, Shape::Single, ParamKey::VMax);
  t.header.kappa = -1;
  t.header.v_max = -1;
  CHECK_TRUE(upload(r.link, t).ok);
}
