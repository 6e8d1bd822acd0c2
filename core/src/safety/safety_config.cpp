#include "vf/safety/safety_config.hpp"

namespace vf::safety {

std::uint32_t ticks_in(Real duration_s, Real period_s, std::uint32_t floor) {
  const Real ticks = duration_s / period_s + Real(0.5);
  const std::uint32_t n = ticks >= Real(4.0e9F) ? 4000000000U : static_cast<std::uint32_t>(ticks);
  return n < floor ? floor : n;
}

Real seconds_between(std::uint64_t a_us, std::uint64_t b_us) {
  return b_us > a_us ? static_cast<Real>(b_us - a_us) * 1e-6F : Real(0);
}

namespace {

// Halvings of the 64-bit range of microseconds: the bisection's bound.
constexpr int kMicrosecondBisections = 64;

}  // namespace

std::uint64_t microseconds_within(Real limit_s) {
  const auto within = [limit_s](std::uint64_t d_us) { return seconds_between(0, d_us) <= limit_s; };
  std::uint64_t lo = 0;  // within, for limit_s >= 0
  std::uint64_t hi = ~std::uint64_t{0};
  if (within(hi) || !within(lo)) return hi;
  // Bisection: lo within, hi not.
  // bound: kMicrosecondBisections
  for (int i = 0; i < kMicrosecondBisections && hi - lo > 1; ++i) {
    const std::uint64_t mid = lo + (hi - lo) / 2;
    (within(mid) ? lo : hi) = mid;
  }
  return lo;
}

ConfigError check(const SafetyConfig& c) {
  // Each value against its row of the parameter table (vf/parameters.hpp);
  // then the relations between them.
  const RowValue scalars[] = {
      {ParamKey::ForceCodeMin, static_cast<Real>(c.force_code_min)},
      {ParamKey::ForceCodeMax, static_cast<Real>(c.force_code_max)},
      {ParamKey::ForceRailMarginCodes, static_cast<Real>(c.force_rail_margin_codes)},
      {ParamKey::ForceStuckS, c.force_stuck_s},
      {ParamKey::MaxJointSpeedMps, c.max_joint_speed_mps},
      {ParamKey::EncoderJumpMarginM, c.encoder_jump_margin_m},
      {ParamKey::FollowingErrorLimitM, c.following_error_limit_m},
      {ParamKey::FollowingErrorTimeS, c.following_error_time_s},
      {ParamKey::OverrunFactor, c.overrun_factor},
      {ParamKey::MaxVelocityMps, c.max_velocity_mps},
      {ParamKey::MaxAccelerationMps2, c.max_acceleration_mps2},
      {ParamKey::VisionStaleFrames, static_cast<Real>(c.vision_stale_frames)},
      {ParamKey::VisionSafeMode, static_cast<Real>(static_cast<std::uint8_t>(c.vision_safe_mode))},
      {ParamKey::SlowSpeedMps, c.slow_speed_mps},
      {ParamKey::BucketLimit, c.bucket_limit},
      {ParamKey::BucketLeakPerS, c.bucket_leak_per_s},
      {ParamKey::HostSilenceS, c.host_silence_s},
  };
  const ConfigError e = check_rows(scalars);
  if (!e.ok()) return e;
  for (int i = 0; i < 3; ++i) {
    if (!param_ok(ParamKey::WorkspaceMinM, c.workspace_min_m(i))) return table_error(ParamKey::WorkspaceMinM, i);
    if (!param_ok(ParamKey::WorkspaceMaxM, c.workspace_max_m(i))) return table_error(ParamKey::WorkspaceMaxM, i);
  }
  if (!(c.force_code_min < c.force_code_max)) {
    return ConfigError::at("safety.force_code_min", "must be below force_code_max");
  }
  const std::int64_t span = static_cast<std::int64_t>(c.force_code_max) - c.force_code_min;
  if (2 * static_cast<std::int64_t>(c.force_rail_margin_codes) >= span) {
    return ConfigError::at("safety.force_rail_margin_codes", "must be below half the code range");
  }
  for (int i = 0; i < 3; ++i) {
    if (!(c.workspace_min_m(i) < c.workspace_max_m(i))) {
      return ConfigError::at("safety.workspace_min_m", "must be below workspace_max_m", i);
    }
  }
  if (!(c.slow_speed_mps <= c.max_velocity_mps)) {
    return ConfigError::at("safety.slow_speed_mps", "must be <= max_velocity_mps");
  }
  return ConfigError::none();
}

}  // namespace vf::safety
