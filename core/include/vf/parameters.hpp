#pragma once
// The one declaration of every scalar parameter of the fixture and the
// controller configuration: a stable id, the name that docs/fixture-format.md
// (and docs/protocol.md for the ParamSet ones) spells, the unit, the range and
// whether it may change while the robot runs. Every entry point checks
// through this table: check_fixture_config (TOML files, TaskUpload, the config
// image), Controller::check_param (ParamSet), runtime::check, the host's TOML
// readers and vflink. Static data only: no heap, no initialisation order.
//
// Upper bounds (where the physics gives none, they are chosen so that the
// robot can still do anything a bench manipulator does, and so that every
// product the fixture math forms stays far inside single precision):
// - positions (target, point, start, switch_center): each coordinate in
//   [-10, 10] m. The paper's stages travel a few centimetres; 10 m is beyond
//   any bench robot, and squared distances (<= 1200 m^2) stay exact enough.
// - c in (0, 10] (m/s)/N: at 10, a 0.1 N touch already asks for 1 m/s, two
//   orders of magnitude beyond the paper's 10 mm/s saturation.
// - k_d in [0, 1e7] 1/m: 1e7 turns delta by 45 degrees at 0.1 um of error,
//   below the encoder resolution; the shipped scenarios use up to 1e5.
// - s1 in (0, 100], s2 in [0, 1e4] s/m: k_f of eq. (31) stays below about
//   1e5 at the speeds v_max allows.
// - kappa in [0, 10] m/s and v_max in (0, 10] m/s, or +infinity (no knee, no
//   clamp; a negative value on the wire).
// - gains (k_c, positioning k_v, k_p, servo k_p, k_v) bounded so that one
//   control period of 0.1 ms cannot turn an error of 10 m into an overflow.
// - counts_per_m in [1e3, 1e9]: 1 mm to 1 nm per count (a coarse belt drive
//   to an interferometer); the shipped stages use 1e6 to 1e7.
// - force_channels 1..8 (the HAL's channels); tare_samples 1..60000 (a
//   minute at 1 kHz, the most vfsim's tare_s maps to).
// - newtons_per_duty in (0, 1e5] N per axis: beyond any bench stage's motor
//   (the shipped ones give 20 to a few hundred N); duty_limit in (0, 1].
// - Force codes: force_code_min in [-16777215, 16777214] and force_code_max
//   in [-16777214, 16777215], min below max: a 24-bit converter, signed or
//   offset binary, with every code exact in single precision (so a code
//   beyond the bounds cannot round into them); force_rail_margin_codes in
//   [0, 1048576] (6 % of a 24-bit range) and below half the code range.
// - Safety speeds as the fixture's: max_joint_speed_mps, max_velocity_mps in
//   (0, 10] m/s and slow_speed_mps in [0, 10] m/s, at most max_velocity_mps.
//   max_acceleration_mps2 in (0, 1e6]: its top lets a command reverse from
//   +10 to -10 m/s within one tick at 10 kHz (2e5 m/s^2), so 1e6 turns the
//   check off (the replay benchmark does).
// - encoder_jump_margin_m in [0, 1] m and following_error_limit_m in (0, 1] m
//   (the servo's own clamp, max_following_error_m, has the same range): 1 m
//   is beyond any stage's following error, so it turns the check off.
// - workspace_min_m each coordinate in [-10, 10), workspace_max_m in
//   (-10, 10], min below max on every axis: the positions' range.
// - Times: force_stuck_s and host_silence_s in [0, 60] s (0 off),
//   following_error_time_s in [0, 10] s; overrun_factor in (1, 1000]
//   periods (the host board's Linux process uses 100).
// - vision_stale_frames 1..100 (3 s at 30 Hz; vision_timeout_s caps it
//   anyway); vision_safe_mode 0 (stop) or 1 (isotropic slow).
// - bucket_limit in [0, 1000] events and bucket_leak_per_s in [0, 1000] 1/s:
//   a link that loses a thousand frames is broken.
#include "vf/types.hpp"

#include <cstddef>
#include <cstdint>

namespace vf {

// Stable ids. 1..31 are the ParamSet ids of the wire (protocol::ParamId has
// the same numbers); the others name parameters that only a TaskUpload, a
// configuration file or the config image sets. A Nack of a TaskUpload names
// the field by this id (docs/protocol.md, "Nack").
enum class ParamKey : std::uint8_t {
  // ParamSet.
  C = 1,
  CTau = 2,
  KD = 3,
  S1 = 4,
  S2 = 5,
  Kappa = 6,
  VMax = 7,
  ServoKp = 8,
  ServoKv = 9,
  TelemetryDecimation = 10,
  ForceCutoffHz = 11,
  VelocityCutoffHz = 12,
  VisionTimeoutS = 13,
  ParamRampS = 14,
  VisionMode = 15,
  AccumulateSpacingM = 16,
  MaxFollowingErrorM = 17,
  // The fixture (TaskUpload, fixture files).
  Target = 32,
  PlanePoint = 33,
  PlaneNormal = 34,
  TubeRadius = 35,
  Epsilon = 36,        // tube and cone
  ShapeN = 37,         // tube and cone
  ConeStart = 38,
  ConeAlphaDeg = 39,
  SphereRadius = 40,
  KC = 41,
  KV = 42,
  KP = 43,
  ReferenceSpeed = 44,
  SlowRadius = 45,
  SlowFloor = 46,
  Tolerance = 47,
  SmoothingSamples = 48,
  ControlPeriod = 49,
  SwitchRadius = 50,
  SwitchCenter = 51,
  SwitchS = 52,
  BlendSamples = 53,
  LateralAccel = 54,        // vf/curvature_speed.hpp
  CurvatureLookahead = 55,
  // The controller configuration (config image, runtime::check).
  RateHz = 64,
  MaxShiftM = 65,
  LeadTimeS = 66,
  CurvatureMinBaselineM = 67,
  CurvatureSmoothing = 68,
  MaxCurvaturePerM = 69,
  // Sensing and servo (vf/runtime/sensing.hpp, servo.hpp).
  CountsPerM = 70,
  ForceChannels = 71,
  TareSamples = 72,
  NewtonsPerDuty = 73,
  DutyLimit = 74,
  // The supervisor's thresholds (vf/safety/supervisor.hpp).
  ForceCodeMin = 75,
  ForceCodeMax = 76,
  ForceRailMarginCodes = 77,
  ForceStuckS = 78,
  MaxJointSpeedMps = 79,
  EncoderJumpMarginM = 80,
  FollowingErrorLimitM = 81,
  FollowingErrorTimeS = 82,
  OverrunFactor = 83,
  WorkspaceMinM = 84,
  WorkspaceMaxM = 85,
  MaxVelocityMps = 86,
  MaxAccelerationMps2 = 87,
  VisionStaleFrames = 88,
  VisionSafeMode = 89,
  SlowSpeedMps = 90,
  BucketLimit = 91,
  BucketLeakPerS = 92,
  HostSilenceS = 93,
  // The fixture stage's rate as a divisor of rate_hz (the servo's).
  FixtureRateDivisor = 94,
  // Keys without a numeric range, named by problems of structure.
  Kind = 96,
  Switch = 97,
  FromTube = 98,
  Segment = 99,
  Geometry = 100,  // a geometry slot on the wire that the segment's kind does not use
  // The no-progress notice (vf/progress_monitor.hpp).
  StallTimeS = 101,
  MinProgressM = 102,
};

enum class ParamType : std::uint8_t {
  Number,          // one finite float in the range
  RealOrInfinity,  // the same, or +infinity
  Integer,         // an integral value in the range
  Vector,          // three floats, each in the range
  Structure,       // no range: a key named by problems of structure
};

// Whether a ParamSet may change it, and when.
enum class Live : std::uint8_t {
  NotSettable,       // not a ParamSet parameter
  Always,            // also while running (ramped where docs/protocol.md says)
  StatelessFixture,  // while running only where Controller::k_d_live() holds (k_d)
  WhileStopped,      // not while running or taring: Nack busy (vision_mode)
};

struct ParamInfo {
  ParamKey key;
  const char* name;  // as docs/fixture-format.md and docs/protocol.md spell it
  const char* unit;  // "1" when dimensionless
  ParamType type;
  Live live;
  Real min;
  Real max;
  bool min_open;
  bool max_open;
  const char* range;    // e.g. "(0, 10]"
  const char* problem;  // e.g. "must be in (0, 10] (m/s)/N"
};

std::size_t param_count();
const ParamInfo& param_at(std::size_t i);
// Every key has a row; an id that is not a key gives nullptr.
const ParamInfo* find_param(std::uint8_t id);
const ParamInfo& param_info(ParamKey key);
// By name; nullptr when unknown.
const ParamInfo* find_param(const char* name);
// The row of a ParamSet id (Live != NotSettable), or nullptr.
const ParamInfo* settable_param(std::uint8_t id);

// Whether a value is allowed. Vector rows check each component.
bool param_ok(const ParamInfo& p, Real v);
inline bool param_ok(ParamKey k, Real v) { return param_ok(param_info(k), v); }
bool param_ok(ParamKey k, const Vec3& v);

// Nack detail of a TaskUpload refused for a field (NackReason::FieldInvalid):
// the ParamKey in the low byte; in the high byte, the segment in bits 0-3
// (kTaskWide: the header's keys, or the task as a whole) and, in bit 7,
// kRelationFlag when the value is inside its range but conflicts with
// another key (epsilon > radius, a cone's start at its target, ...).
constexpr unsigned kTaskWide = 0x0F;
constexpr unsigned kRelationFlag = 0x80;
constexpr std::uint16_t field_detail(int segment, ParamKey key, bool relation = false) {
  return static_cast<std::uint16_t>(
      ((((segment < 0 || segment >= static_cast<int>(kTaskWide)) ? kTaskWide : static_cast<unsigned>(segment)) |
        (relation ? kRelationFlag : 0U))
       << 8U) |
      static_cast<unsigned>(key));
}
constexpr int detail_segment(std::uint16_t detail) {
  return ((detail >> 8U) & kTaskWide) == kTaskWide ? -1 : static_cast<int>((detail >> 8U) & kTaskWide);
}
constexpr bool detail_relation(std::uint16_t detail) { return ((detail >> 8U) & kRelationFlag) != 0; }
constexpr std::uint8_t detail_key(std::uint16_t detail) { return static_cast<std::uint8_t>(detail & 0xFFU); }

// Such a detail as text, e.g. "segment 0, c_tau: must be in [0, 1]" or, for
// the task-wide keys, "c: must be in (0, 10] (m/s)/N"; with kRelationFlag,
// "segment 1, epsilon: conflicts with another key". Writes at most
// capacity - 1 characters and a terminating zero; returns the length
// written. An unknown key gives "segment 0, field 200".
std::size_t describe_field_detail(std::uint16_t detail, char* out, std::size_t capacity);

}  // namespace vf
