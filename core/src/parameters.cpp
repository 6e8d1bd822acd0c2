// The parameter table of vf/parameters.hpp. Each row is written once: the
// range text and the problem text are made from the same tokens as the
// numbers, so they cannot disagree.
#include "vf/parameters.hpp"

#include <cstring>

namespace vf {
namespace {

// One row: lb and rb are "[" or "(" and "]" or ")"; what says what kind of
// value it is; unit_text is " " unit, or "" for a dimensionless one.
#define VF_PARAM(key, name, unit, unit_text, type, live, what, lb, lo, hi, rb, tail)                        \
  ParamInfo {                                                                                              \
    ParamKey::key, name, unit, ParamType::type, Live::live, Real(lo), Real(hi), (lb)[0] == '(',            \
        (rb)[0] == ')', lb #lo ", " #hi rb, what " " lb #lo ", " #hi rb unit_text tail                     \
  }
#define VF_REAL(key, name, unit, live, lb, lo, hi, rb) \
  VF_PARAM(key, name, unit, " " unit, Number, live, "must be in", lb, lo, hi, rb, "")
#define VF_RATIO(key, name, live, lb, lo, hi, rb) VF_PARAM(key, name, "1", "", Number, live, "must be in", lb, lo, hi, rb, "")
#define VF_LIMIT(key, name, unit, live, lb, lo, hi, rb) \
  VF_PARAM(key, name, unit, " " unit, RealOrInfinity, live, "must be in", lb, lo, hi, rb, ", or infinity")
#define VF_INT(key, name, unit, live, lo, hi) \
  VF_PARAM(key, name, unit, " " unit, Integer, live, "must be an integer in", "[", lo, hi, "]", "")
#define VF_VEC(key, name, unit, lo, hi) VF_VECTOR(key, name, unit, "[", lo, hi, "]")
#define VF_VECTOR(key, name, unit, lb, lo, hi, rb) \
  VF_PARAM(key, name, unit, " " unit, Vector, NotSettable, "must be 3 numbers, each in", lb, lo, hi, rb, "")
#define VF_KEY(key, name, problem) \
  ParamInfo { ParamKey::key, name, "", ParamType::Structure, Live::NotSettable, 0, 0, false, false, "", problem }

constexpr ParamInfo kParams[] = {
    // ParamSet, in id order (docs/protocol.md, "ParamSet").
    VF_REAL(C, "c", "(m/s)/N", Always, "(", 0, 10, "]"),
    VF_RATIO(CTau, "c_tau", Always, "[", 0, 1, "]"),
    VF_REAL(KD, "k_d", "1/m", StatelessFixture, "[", 0, 1e7, "]"),
    VF_RATIO(S1, "s1", Always, "(", 0, 100, "]"),
    VF_REAL(S2, "s2", "s/m", Always, "[", 0, 1e4, "]"),
    VF_LIMIT(Kappa, "kappa", "m/s", Always, "[", 0, 10, "]"),
    VF_LIMIT(VMax, "v_max", "m/s", Always, "(", 0, 10, "]"),
    VF_REAL(ServoKp, "k_p", "N/m", Always, "(", 0, 1e7, "]"),
    VF_REAL(ServoKv, "k_v", "N s/m", Always, "[", 0, 1e6, "]"),
    VF_INT(TelemetryDecimation, "telemetry_decimation", "ticks", Always, 1, 1000),
    VF_REAL(ForceCutoffHz, "force_cutoff_hz", "Hz", Always, "[", 0, 1e6, "]"),
    VF_REAL(VelocityCutoffHz, "velocity_cutoff_hz", "Hz", Always, "[", 0, 1e6, "]"),
    VF_REAL(VisionTimeoutS, "vision_timeout_s", "s", Always, "(", 0, 60, "]"),
    VF_REAL(ParamRampS, "param_ramp_s", "s", Always, "[", 0, 10, "]"),
    VF_PARAM(VisionMode, "vision_mode", "1", " (0 off, 1 paper, 2 accumulate)", Integer, WhileStopped,
             "must be an integer in", "[", 0, 2, "]", ""),
    VF_REAL(AccumulateSpacingM, "accumulate_spacing_m", "m", Always, "[", 0, 1, "]"),
    VF_REAL(MaxFollowingErrorM, "max_following_error_m", "m", Always, "(", 0, 1, "]"),
    // The fixture (docs/fixture-format.md).
    VF_VEC(Target, "target", "m", -10, 10),
    VF_VEC(PlanePoint, "point", "m", -10, 10),
    VF_VEC(PlaneNormal, "normal", "1", -1e6, 1e6),
    VF_REAL(TubeRadius, "radius", "m", NotSettable, "(", 0, 1, "]"),
    VF_REAL(Epsilon, "epsilon", "m", NotSettable, "(", 0, 1, "]"),
    VF_INT(ShapeN, "n", "1", NotSettable, 1, 16),
    VF_VEC(ConeStart, "start", "m", -10, 10),
    VF_REAL(ConeAlphaDeg, "alpha_deg", "degree", NotSettable, "(", 0, 90, ")"),
    VF_REAL(SphereRadius, "positioning.sphere_radius", "m", NotSettable, "[", 0, 1, "]"),
    VF_REAL(KC, "positioning.k_c", "1/s", NotSettable, "(", 0, 1e6, "]"),
    VF_VEC(KV, "positioning.k_v", "1/s", 0, 1e6),
    VF_VEC(KP, "positioning.k_p", "1/s^2", 0, 1e6),
    VF_REAL(ReferenceSpeed, "positioning.reference_speed", "m/s", NotSettable, "[", 0, 10, "]"),
    VF_REAL(SlowRadius, "positioning.slow_radius", "m", NotSettable, "[", 0, 10, "]"),
    VF_REAL(SlowFloor, "positioning.slow_floor", "m/s", NotSettable, "(", 0, 10, "]"),
    VF_REAL(Tolerance, "positioning.tolerance", "m", NotSettable, "[", 0, 1, "]"),
    VF_INT(SmoothingSamples, "positioning.smoothing_samples", "ticks", NotSettable, 0, 1000),
    VF_REAL(ControlPeriod, "positioning.control_period", "s", NotSettable, "(", 0, 10, "]"),
    VF_REAL(SwitchRadius, "switch_radius", "m", NotSettable, "(", 0, 10, "]"),
    VF_VEC(SwitchCenter, "switch_center", "m", -10, 10),
    VF_REAL(SwitchS, "switch_s", "m", NotSettable, "[", 0, 1e3, "]"),
    VF_INT(BlendSamples, "blend_samples", "ticks", NotSettable, 0, 1000),
    VF_REAL(LateralAccel, "curvature_speed.lateral_accel", "m/s^2", NotSettable, "[", 0, 100, "]"),
    VF_REAL(CurvatureLookahead, "curvature_speed.lookahead", "m", NotSettable, "[", 0, 1, "]"),
    // The controller (vf/runtime/controller.hpp).
    VF_REAL(RateHz, "rate_hz", "Hz", NotSettable, "[", 100, 10000, "]"),
    VF_INT(FixtureRateDivisor, "fixture_rate_divisor", "ticks", NotSettable, 1, 100),
    VF_REAL(MaxShiftM, "vision_prediction.max_shift_m", "m", NotSettable, "[", 0, 1, "]"),
    VF_REAL(LeadTimeS, "vision_prediction.lead_time_s", "s", NotSettable, "[", 0, 1, "]"),
    VF_REAL(CurvatureMinBaselineM, "vision_prediction.curvature_min_baseline_m", "m", NotSettable, "[", 0, 1, "]"),
    VF_RATIO(CurvatureSmoothing, "vision_prediction.curvature_smoothing", NotSettable, "(", 0, 1, "]"),
    VF_REAL(MaxCurvaturePerM, "vision_prediction.max_curvature_per_m", "1/m", NotSettable, "[", 0, 1e6, "]"),
    VF_REAL(CountsPerM, "sensing.axis.counts_per_m", "1/m", NotSettable, "[", 1e3, 1e9, "]"),
    VF_INT(ForceChannels, "sensing.force_channels", "channels", NotSettable, 1, 8),
    VF_INT(TareSamples, "sensing.tare_samples", "samples", NotSettable, 1, 60000),
    VF_VECTOR(NewtonsPerDuty, "servo.newtons_per_duty", "N", "(", 0, 1e5, "]"),
    VF_RATIO(DutyLimit, "servo.duty_limit", NotSettable, "(", 0, 1, "]"),
    // The supervisor (vf/safety/supervisor.hpp).
    VF_INT(ForceCodeMin, "safety.force_code_min", "codes", NotSettable, -16777215, 16777214),
    VF_INT(ForceCodeMax, "safety.force_code_max", "codes", NotSettable, -16777214, 16777215),
    VF_INT(ForceRailMarginCodes, "safety.force_rail_margin_codes", "codes", NotSettable, 0, 1048576),
    VF_REAL(ForceStuckS, "safety.force_stuck_s", "s", NotSettable, "[", 0, 60, "]"),
    VF_REAL(MaxJointSpeedMps, "safety.max_joint_speed_mps", "m/s", NotSettable, "(", 0, 10, "]"),
    VF_REAL(EncoderJumpMarginM, "safety.encoder_jump_margin_m", "m", NotSettable, "[", 0, 1, "]"),
    VF_REAL(FollowingErrorLimitM, "safety.following_error_limit_m", "m", NotSettable, "(", 0, 1, "]"),
    VF_REAL(FollowingErrorTimeS, "safety.following_error_time_s", "s", NotSettable, "[", 0, 10, "]"),
    VF_REAL(OverrunFactor, "safety.overrun_factor", "periods", NotSettable, "(", 1, 1000, "]"),
    VF_VECTOR(WorkspaceMinM, "safety.workspace_min_m", "m", "[", -10, 10, ")"),
    VF_VECTOR(WorkspaceMaxM, "safety.workspace_max_m", "m", "(", -10, 10, "]"),
    VF_REAL(MaxVelocityMps, "safety.max_velocity_mps", "m/s", NotSettable, "(", 0, 10, "]"),
    VF_REAL(MaxAccelerationMps2, "safety.max_acceleration_mps2", "m/s^2", NotSettable, "(", 0, 1e6, "]"),
    VF_INT(VisionStaleFrames, "safety.vision_stale_frames", "frames", NotSettable, 1, 100),
    VF_PARAM(VisionSafeMode, "safety.vision_safe_mode", "1", " (0 stop, 1 isotropic slow)", Integer, NotSettable,
             "must be an integer in", "[", 0, 1, "]", ""),
    VF_REAL(SlowSpeedMps, "safety.slow_speed_mps", "m/s", NotSettable, "[", 0, 10, "]"),
    VF_REAL(BucketLimit, "safety.bucket_limit", "events", NotSettable, "[", 0, 1000, "]"),
    VF_REAL(BucketLeakPerS, "safety.bucket_leak_per_s", "1/s", NotSettable, "[", 0, 1000, "]"),
    VF_REAL(HostSilenceS, "safety.host_silence_s", "s", NotSettable, "[", 0, 60, "]"),
    // The no-progress notice (vf/progress_monitor.hpp).
    VF_REAL(StallTimeS, "progress.stall_time_s", "s", NotSettable, "[", 0, 3600, "]"),
    VF_REAL(MinProgressM, "progress.min_progress_m", "m", NotSettable, "[", 0, 1, "]"),
    // Structure.
    VF_KEY(Kind, "kind", "is not a kind this fixture or segment can have"),
    VF_KEY(Switch, "switch", "is not a switch this segment can have"),
    VF_KEY(FromTube, "from_tube", "needs a tube segment before it that switches at a sphere"),
    VF_KEY(Segment, "segment", "a task has 1 to 8 segments"),
    VF_KEY(Geometry, "geometry", "must be a finite number of computable size, used or not"),
};

#undef VF_KEY
#undef VF_VEC
#undef VF_VECTOR
#undef VF_INT
#undef VF_LIMIT
#undef VF_RATIO
#undef VF_REAL
#undef VF_PARAM

constexpr std::size_t kParamCount = sizeof(kParams) / sizeof(kParams[0]);

constexpr bool ids_unique() {
  for (std::size_t i = 0; i < kParamCount; ++i)
    for (std::size_t j = i + 1; j < kParamCount; ++j)
      if (kParams[i].key == kParams[j].key) return false;
  return true;
}
static_assert(ids_unique(), "every parameter has one row");

bool in_range(const ParamInfo& p, Real v) {
  const bool above_min = p.min_open ? v > p.min : v >= p.min;
  const bool below_max = p.max_open ? v < p.max : v <= p.max;
  return above_min && below_max;
}

// Appends to a zero-terminated buffer, cutting at its capacity.
struct Text {
  char* out = nullptr;
  std::size_t capacity = 0;
  std::size_t size = 0;
  void add(const char* s) {
    // bound: the caller's buffer capacity, at most kMaxPayload in every caller
    for (; *s != '\0' && size + 1 < capacity; ++s) out[size++] = *s;
    out[size] = '\0';
  }
  void add(unsigned n) {
    char digits[4] = {};
    std::size_t k = 0;
    // bound: sizeof digits
    do {
      digits[k++] = static_cast<char>('0' + n % 10U);
      n /= 10U;
    } while (n != 0 && k < sizeof digits);
    char one[2] = {};
    while (k > 0) {
      one[0] = digits[--k];
      add(one);
    }
  }
};

}  // namespace

std::size_t describe_field_detail(std::uint16_t detail, char* out, std::size_t capacity) {
  if (out == nullptr || capacity == 0) return 0;
  Text t{out, capacity};
  out[0] = '\0';
  const int segment = detail_segment(detail);
  if (segment >= 0) {
    t.add("segment ");
    t.add(static_cast<unsigned>(segment));
    t.add(", ");
  }
  const ParamInfo* p = find_param(detail_key(detail));
  if (p == nullptr) {
    t.add("field ");
    t.add(static_cast<unsigned>(detail_key(detail)));
    return t.size;
  }
  t.add(p->name);
  t.add(": ");
  t.add(detail_relation(detail) || p->type == ParamType::Structure ? "conflicts with another key" : p->problem);
  return t.size;
}

std::size_t param_count() { return kParamCount; }

const ParamInfo& param_at(std::size_t i) { return kParams[i < kParamCount ? i : 0]; }

const ParamInfo* find_param(std::uint8_t id) {
  for (const ParamInfo& p : kParams)
    if (static_cast<std::uint8_t>(p.key) == id) return &p;
  return nullptr;
}

const ParamInfo& param_info(ParamKey key) {
  const ParamInfo* p = find_param(static_cast<std::uint8_t>(key));
  return p != nullptr ? *p : kParams[0];
}

const ParamInfo* find_param(const char* name) {
  if (name == nullptr) return nullptr;
  for (const ParamInfo& p : kParams)
    if (std::strcmp(p.name, name) == 0) return &p;
  return nullptr;
}

const ParamInfo* settable_param(std::uint8_t id) {
  const ParamInfo* p = find_param(id);
  return p != nullptr && p->live != Live::NotSettable ? p : nullptr;
}

bool param_ok(const ParamInfo& p, Real v) {
  switch (p.type) {
    case ParamType::Structure: return true;
    case ParamType::RealOrInfinity:
      if (v == kInfinity) return true;
      return is_finite(v) && in_range(p, v);
    case ParamType::Integer:
      return is_finite(v) && in_range(p, v) && static_cast<Real>(static_cast<std::int32_t>(v)) == v;
    case ParamType::Number:
    case ParamType::Vector:
      return is_finite(v) && in_range(p, v);
  }
  return false;
}

bool param_ok(ParamKey k, const Vec3& v) {
  const ParamInfo& p = param_info(k);
  return param_ok(p, v.x()) && param_ok(p, v.y()) && param_ok(p, v.z());
}

}  // namespace vf
