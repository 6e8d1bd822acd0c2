#pragma once
// Every threshold of the safety layer (docs/safety.md justifies each
// default), and what "computable" means for a value.
#include "vf/config_error.hpp"
#include "vf/types.hpp"

#include <cmath>
#include <cstring>

namespace vf::safety {

// A value this large cannot be computed with: its square overflows binary32
// (sqrt(FLT_MAX) is about 1.8e19), so a norm or a dot product becomes inf.
// The detectors treat it like inf (Fault::NonFinite).
constexpr Real kMaxComputable = 1.0e18F;
// |x| < kMaxComputable is false for NaN (every comparison with NaN is) and
// for +-inf: one comparison decides finite and in range. It is made on the
// bits, without the sign (IEEE-754 binary32 of the same sign order as their
// bit patterns; NaN's and inf's patterns lie above kMaxComputable's): one
// integer compare, no FPU compare and flag transfer.
constexpr std::uint32_t kMaxComputableBitsWithoutSign = 0x5D5E0B6BU << 1;  // 1.0e18F = 0x5D5E0B6B
inline bool is_computable(Real x) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  return (bits << 1) < kMaxComputableBitsWithoutSign;
}
inline bool is_computable(const Vec3& v) {
  return is_computable(v.x()) && is_computable(v.y()) && is_computable(v.z());
}

enum class VisionSafeMode : std::uint8_t {
  Stop = 0,           // stale vision: Reaction::Hold (v = 0)
  IsotropicSlow = 1,  // stale vision: Reaction::IsotropicSlow
};

struct SafetyConfig {
  // Force ADC. A code within rail_margin of a rail is saturated (the
  // converter is non-linear there); a code beyond the range cannot come from
  // the converter at all. Defaults: a 24-bit signed converter (ATI-style
  // DAQ); a board sets its converter's range.
  std::int32_t force_code_min = -8388608;
  std::int32_t force_code_max = 8388607;
  std::int32_t force_rail_margin_codes = 16;
  // Frozen codes while driving: all channels bit-identical for this long.
  // A live strain-gauge bridge shows several LSB of noise at every sample,
  // so a board with such a converter sets about 0.25 s. 0 (the default)
  // disables it: simulated and fake converters without noise are frozen by
  // construction. A driver that knows its sample is old reports
  // kForceTimeout, which latches Fault::ForceTimeout at once.
  Real force_stuck_s = 0;

  // Encoder jump: more motion in one tick than the stage's top speed allows,
  // plus a margin of a few counts for quantisation.
  Real max_joint_speed_mps = 0.1F;
  Real encoder_jump_margin_m = 10.0e-6F;

  // Servo following error |x_d - x| (per axis) over the limit for longer
  // than following_error_time_s. Must stay below the servo's own clamp
  // (ServoConfig::max_following_error_m, 2 mm by default).
  Real following_error_limit_m = 0.001F;
  Real following_error_time_s = 0.02F;

  // A tick that starts more than overrun_factor periods after the last one.
  Real overrun_factor = 1.5F;

  // The workspace box in the base frame (tool position and path points).
  Vec3 workspace_min_m = Vec3::Constant(-0.1F);
  Vec3 workspace_max_m = Vec3::Constant(0.1F);

  // Command limits on the fixture's velocity after scaling.
  Real max_velocity_mps = 0.05F;
  Real max_acceleration_mps2 = 20.0F;

  // Vision: stale when older than vision_stale_frames measured frame
  // intervals (capped by the runtime's vision_timeout_s).
  std::uint8_t vision_stale_frames = 3;
  VisionSafeMode vision_safe_mode = VisionSafeMode::Stop;
  Real slow_speed_mps = 0.001F;  // isotropic-slow: |v| <= 1 mm/s

  // Link integrity: bad frames and sequence anomalies fill a leaky bucket
  // each (one unit per event, leaking bucket_leak_per_s); more than
  // bucket_limit units latch the fault.
  Real bucket_limit = 3;
  Real bucket_leak_per_s = 1;

  // No valid frame from the host for this long while driving; 0 (the
  // default) disables it. Protocol v1 has no heartbeat message, so a host
  // that streams nothing is normal with vision off; with vision on, the
  // measurement stream is the heartbeat and vision staleness catches its
  // loss within 3 frames. A host that sends a frame at least every T sets
  // about 2 T.
  Real host_silence_s = 0;
};

ConfigError check(const SafetyConfig& c);

// Ticks in `duration_s` at `period_s`, rounded, at least `floor`.
std::uint32_t ticks_in(Real duration_s, Real period_s, std::uint32_t floor);
// Seconds between two microsecond stamps (b after a); 0 when b is not after a.
Real seconds_between(std::uint64_t a_us, std::uint64_t b_us);
// The longest interval in whole microseconds that seconds_between does not
// make longer than limit_s (limit_s >= 0): for b after a,
//   seconds_between(a, b) > limit_s  exactly when  b - a > microseconds_within(limit_s),
// since seconds_between grows with b - a. A detector compares integers per
// tick, with the same answers (no int64 -> float conversion per tick).
// UINT64_MAX when no interval is longer (limit_s inf or NaN).
std::uint64_t microseconds_within(Real limit_s);
// Inside the box [lo, hi], its faces included (every tick: inline).
inline bool in_box(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return p.x() >= lo.x() && p.y() >= lo.y() && p.z() >= lo.z() && p.x() <= hi.x() && p.y() <= hi.y() &&
         p.z() <= hi.z();
}

}  // namespace vf::safety
