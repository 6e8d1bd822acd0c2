#include "vf/safety/supervisor.hpp"

#include "vf/protocol/saturating.hpp"

namespace vf::safety {
namespace {

using protocol::saturating_add;

constexpr std::uint32_t kHalfSequenceSpace = 0x80000000U;

// Seconds between two microsecond stamps (b after a); 0 when b is not after a.
Real seconds_between(std::uint64_t a_us, std::uint64_t b_us) {
  return b_us > a_us ? static_cast<Real>(b_us - a_us) * 1e-6F : Real(0);
}

// Ticks in `duration_s`, rounded, at least `floor`.
std::uint32_t ticks_in(Real duration_s, Real period_s, std::uint32_t floor) {
  const Real ticks = duration_s / period_s + Real(0.5);
  const std::uint32_t n = ticks >= Real(4.0e9F) ? 4000000000U : static_cast<std::uint32_t>(ticks);
  return n < floor ? floor : n;
}

bool in_box(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return p.x() >= lo.x() && p.y() >= lo.y() && p.z() >= lo.z() && p.x() <= hi.x() && p.y() <= hi.y() &&
         p.z() <= hi.z();
}

bool finite_positive(Real v) { return is_finite(v) && v > 0; }

Reaction severity(std::size_t index, VisionSafeMode vision_mode) {
  switch (static_cast<Fault>(index)) {
    // A sensor that cannot be trusted: the servo cannot hold on it (encoder)
    // or the operator's intent is unknown (force); timing is broken.
    case Fault::Encoder:
    case Fault::ForceSaturated:
    case Fault::ForceTimeout:
    case Fault::ForceOutOfRange:
    case Fault::ForceStale:
    case Fault::NonFinite:
    case Fault::WatchdogReset:
    case Fault::EncoderJump:
    case Fault::FollowingError:
    case Fault::LoopOverrun:
    case Fault::ClockBackwards:
      return Reaction::Disable;
    case Fault::VisionStale:
      return vision_mode == VisionSafeMode::IsotropicSlow ? Reaction::IsotropicSlow : Reaction::Hold;
    // The sensors are good, the reference or the command is not: the servo
    // holds the position it has.
    case Fault::VisionBadFrames:
    case Fault::VisionSequence:
    case Fault::VisionTimestamp:
    case Fault::PathInvalid:
    case Fault::WorkspaceExit:
    case Fault::VelocityLimit:
    case Fault::AccelerationLimit:
    case Fault::HostSilence:
      return Reaction::Hold;
  }
  return Reaction::Disable;  // unreachable for a valid index; the safe answer otherwise
}

}  // namespace

ConfigError check(const SafetyConfig& c) {
  // Each value against its row of the parameter table (vf/parameters.hpp);
  // then the relations between them.
  const runtime::RowValue scalars[] = {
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
  const ConfigError e = runtime::check_rows(scalars);
  if (!e.ok()) return e;
  for (int i = 0; i < 3; ++i) {
    if (!param_ok(ParamKey::WorkspaceMinM, c.workspace_min_m(i))) return runtime::table_error(ParamKey::WorkspaceMinM, i);
    if (!param_ok(ParamKey::WorkspaceMaxM, c.workspace_max_m(i))) return runtime::table_error(ParamKey::WorkspaceMaxM, i);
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

ConfigError Supervisor::configure(const SafetyConfig& config, Real period_s, Real command_period_s) {
  ConfigError e = check(config);
  if (!e.ok()) return e;
  if (!finite_positive(period_s)) return ConfigError::at("safety.period_s", "must be finite and > 0");
  if (!finite_positive(command_period_s)) return ConfigError::at("safety.command_period_s", "must be finite and > 0");
  config_ = config;
  period_s_ = period_s;
  command_period_s_ = command_period_s;
  stuck_limit_ticks_ = config.force_stuck_s > 0 ? ticks_in(config.force_stuck_s, period_s, 2) : 0;
  following_limit_ticks_ = ticks_in(config.following_error_time_s, period_s, 1);
  reset_history();
  return e;
}

void Supervisor::reset_history() {
  have_tick_time_ = false;
  active_ = 0;
  last_active_ = 0;
  have_codes_ = false;
  stuck_ticks_ = 0;
  have_x_ = false;
  outside_ = false;
  have_command_ = false;
  last_command_.setZero();
  following_ticks_ = 0;
  vision_was_valid_ = false;
  vision_stale_ = true;
  interval_s_ = 0;
  have_measurement_ = false;
  sequence_bucket_ = 0;
  link_seen_ = false;
  frame_bucket_ = 0;
}

void Supervisor::detect(Fault f, std::uint8_t axis, float value) {
  const std::size_t i = fault_index(f);
  const std::uint32_t bit = fault_bit(f);
  active_ |= bit;
  saturating_add(counters_.detections[i]);
  if ((latched_ & bit) != 0) return;  // the first cause stays on record
  latched_ |= bit;
  new_ |= bit;
  // Between ticks (the host link's poll), the tick that acts on it.
  records_[i].tick = in_tick_ ? tick_ : tick_ + 1;
  records_[i].axis = axis;
  records_[i].value = value;
}

void Supervisor::latch(Fault f, std::uint8_t axis, float value) {
  // A report of a past event (the watchdog reset), not a detector firing on
  // this tick's data: it does not stand in the way of a clear.
  const std::uint32_t active = active_;
  detect(f, axis, value);
  active_ = active;
}

bool Supervisor::request_clear() {
  saturating_add(counters_.clears_requested);
  have_measurement_ = false;
  sequence_bucket_ = 0;
  frame_bucket_ = 0;
  if (latched_ == 0) return true;  // nothing to clear
  // No tick yet since the configuration: no fresh data to clear with.
  if (!have_tick_time_ || active() != 0) {
    saturating_add(counters_.clears_refused);
    return false;
  }
  latched_ = 0;
  new_ = 0;
  return true;
}

std::uint32_t Supervisor::take_new_faults() {
  const std::uint32_t n = new_;
  new_ = 0;
  return n;
}

Reaction Supervisor::reaction() const {
  // Nothing latched is every tick's case: skip the walk over the faults
  // (the tick asks up to three times).
  if (latched_ == 0) return Reaction::None;
  Reaction r = Reaction::None;
  for (std::size_t i = 0; i < kFaultCount; ++i) {
    if ((latched_ & (1U << i)) == 0) continue;
    const Reaction s = severity(i, config_.vision_safe_mode);
    if (static_cast<std::uint8_t>(s) > static_cast<std::uint8_t>(r)) r = s;
  }
  return r;
}

Reaction Supervisor::vision_reaction() const { return severity(fault_index(Fault::VisionStale), config_.vision_safe_mode); }

void Supervisor::begin_tick(std::uint32_t tick, std::uint64_t now_us, bool driving) {
  tick_ = tick;
  in_tick_ = true;
  driving_ = driving;
  if (have_tick_time_) {
    if (now_us < last_tick_us_) {
      detect(Fault::ClockBackwards, 0xFF, static_cast<float>(last_tick_us_ - now_us));
    } else if (driving) {
      const Real dt_s = seconds_between(last_tick_us_, now_us);
      if (dt_s > config_.overrun_factor * period_s_) detect(Fault::LoopOverrun, 0xFF, dt_s);
    }
  }
  last_tick_us_ = now_us;
  have_tick_time_ = true;
  if (!driving) {
    // The next drive starts from rest: no command, no following history.
    last_command_.setZero();
    have_command_ = true;
    following_ticks_ = 0;
    stuck_ticks_ = 0;
  }
}

void Supervisor::check_devices(std::uint8_t encoder_status,
                               const std::int32_t (&codes)[runtime::kMaxForceChannels],
                               std::uint8_t force_channels, std::uint8_t force_status, bool driving) {
  if ((encoder_status & (hal::kEncoderFault | hal::kEncoderTimeout)) != 0) {
    detect(Fault::Encoder, 0xFF, static_cast<float>(encoder_status));
  }
  if ((force_status & hal::kForceSaturated) != 0) detect(Fault::ForceSaturated, 0xFF, 0);
  if ((force_status & hal::kForceTimeout) != 0) detect(Fault::ForceTimeout, 0xFF, 0);
  const std::size_t channels =
      force_channels < runtime::kMaxForceChannels ? force_channels : runtime::kMaxForceChannels;
  const std::int64_t rail_low = static_cast<std::int64_t>(config_.force_code_min) + config_.force_rail_margin_codes;
  const std::int64_t rail_high = static_cast<std::int64_t>(config_.force_code_max) - config_.force_rail_margin_codes;
  bool same = have_codes_;
  for (std::size_t ch = 0; ch < channels; ++ch) {
    const std::int32_t code = codes[ch];
    const auto axis = static_cast<std::uint8_t>(ch);
    if (code < config_.force_code_min || code > config_.force_code_max) {
      detect(Fault::ForceOutOfRange, axis, static_cast<float>(code));
    } else if (code <= rail_low || code >= rail_high) {
      detect(Fault::ForceSaturated, axis, static_cast<float>(code));
    }
    if (code != last_codes_[ch]) same = false;
    last_codes_[ch] = code;
  }
  have_codes_ = true;
  if (stuck_limit_ticks_ == 0 || !driving) return;
  stuck_ticks_ = same ? stuck_ticks_ + (stuck_ticks_ < stuck_limit_ticks_ ? 1U : 0U) : 0U;
  if (stuck_ticks_ >= stuck_limit_ticks_) {
    detect(Fault::ForceStale, 0xFF, static_cast<float>(stuck_ticks_) * period_s_);
  }
}

void Supervisor::check_sensed(const runtime::SensedState& s) {
  const Vec3* vectors[3] = {&s.x_m, &s.v_mps, &s.f_n};
  const std::uint8_t sources[3] = {kWherePosition, kWhereVelocity, kWhereForce};
  for (std::size_t k = 0; k < 3; ++k) {
    for (int i = 0; i < 3; ++i) {
      const Real v = (*vectors[k])(i);
      if (!is_computable(v)) detect(Fault::NonFinite, static_cast<std::uint8_t>(sources[k] | i), v);
    }
  }
  if (!is_computable(s.x_m)) {
    have_x_ = false;  // no position to hold or to compare with
    return;
  }
  if (have_x_) {
    const Real limit_m = config_.max_joint_speed_mps * period_s_ + config_.encoder_jump_margin_m;
    for (int i = 0; i < 3; ++i) {
      const Real step_m = s.x_m(i) > last_x_(i) ? s.x_m(i) - last_x_(i) : last_x_(i) - s.x_m(i);
      if (step_m > limit_m) detect(Fault::EncoderJump, static_cast<std::uint8_t>(i), step_m);
    }
  }
  last_x_ = s.x_m;
  have_x_ = true;
  const bool inside = in_box(s.x_m, config_.workspace_min_m, config_.workspace_max_m);
  if (!inside && !outside_) {
    // Latched on the way out; while outside, filter_command only lets the
    // tool move back in, so a clear outside the box is no deadlock.
    for (int i = 0; i < 3; ++i) {
      if (s.x_m(i) < config_.workspace_min_m(i) || s.x_m(i) > config_.workspace_max_m(i)) {
        detect(Fault::WorkspaceExit, static_cast<std::uint8_t>(i), s.x_m(i));
        break;
      }
    }
  }
  outside_ = !inside;
}

bool Supervisor::check_vision(bool valid, std::uint64_t received_us, std::uint64_t now_us, Real timeout_s) {
  if (valid && received_us != last_received_us_) {
    if (vision_was_valid_ && received_us > last_received_us_) {
      // Running estimate of the frame interval. It starts from the longest
      // interval the timeout allows and moves 1/4 of the way per frame, so
      // two frames arriving together cannot make the threshold tiny.
      const Real interval = seconds_between(last_received_us_, received_us);
      const Real frames = static_cast<Real>(config_.vision_stale_frames);
      if (interval_s_ <= 0) interval_s_ = timeout_s / frames;
      interval_s_ += (interval - interval_s_) * Real(0.25);
    }
    last_received_us_ = received_us;
  }
  Real threshold_s = timeout_s;
  const Real frames_s = static_cast<Real>(config_.vision_stale_frames) * interval_s_;
  if (interval_s_ > 0 && frames_s < threshold_s) threshold_s = frames_s;
  if (threshold_s < 2 * period_s_) threshold_s = 2 * period_s_;
  const Real age_s = valid ? seconds_between(received_us, now_us) : Real(0);
  vision_stale_ = !valid || age_s > threshold_s;
  if (valid) vision_was_valid_ = true;
  if (vision_stale_ && vision_was_valid_) detect(Fault::VisionStale, 0xFF, age_s);
  return vision_stale_;
}

Vec3 Supervisor::filter_command(const Vec3& v_mps, const Vec3& x_m, const Vec3& f_n) {
  for (int i = 0; i < 3; ++i) {
    if (!is_computable(v_mps(i))) {
      detect(Fault::NonFinite, static_cast<std::uint8_t>(kWhereCommand | i), v_mps(i));
      last_command_.setZero();
      return Vec3::Zero();
    }
  }
  const Vec3 previous = last_command_;
  const bool have_previous = have_command_;
  last_command_ = v_mps;
  have_command_ = true;
  const Real speed = v_mps.norm();
  if (speed > config_.max_velocity_mps) {
    detect(Fault::VelocityLimit, 0xFF, speed);
    return Vec3::Zero();
  }
  if (have_previous) {
    const Real acceleration = (v_mps - previous).norm() / command_period_s_;
    if (acceleration > config_.max_acceleration_mps2) {
      detect(Fault::AccelerationLimit, 0xFF, acceleration);
      return Vec3::Zero();
    }
  }
  return workspace_wall(v_mps, x_m, f_n);
}

Vec3 Supervisor::workspace_wall(const Vec3& v_mps, const Vec3& x_m, const Vec3& f_n) const {
  Vec3 v = v_mps;
  if (outside_) {
    for (int i = 0; i < 3; ++i) {
      if (x_m(i) > config_.workspace_max_m(i) && v(i) > 0) v(i) = 0;
      if (x_m(i) < config_.workspace_min_m(i) && v(i) < 0) v(i) = 0;
    }
    // What is left of an anisotropic command can run against the push
    // (the part removed was the one along it): hold still instead.
    if (v.dot(f_n) < 0) return Vec3::Zero();
  }
  return v;
}

Vec3 Supervisor::safe_command(Reaction r, const Vec3& f_n, Real c, Real v_max_mps) const {
  if (r != Reaction::IsotropicSlow || !is_computable(f_n) || !is_computable(c)) return Vec3::Zero();
  Vec3 v = c * f_n;
  const Real speed = v.norm();
  if (!is_computable(speed)) return Vec3::Zero();
  // The user's v_max holds in the safe mode too.
  const Real limit = v_max_mps < config_.slow_speed_mps ? v_max_mps : config_.slow_speed_mps;
  if (speed > limit) v *= limit / speed;
  return v;
}

void Supervisor::check_servo(const runtime::ServoOutput& out, const Vec3& x_m) {
  bool over = false;
  Real worst_m = 0;
  std::uint8_t worst_axis = 0;
  for (int i = 0; i < 3; ++i) {
    if (!is_computable(out.duty(i))) {
      detect(Fault::NonFinite, static_cast<std::uint8_t>(kWhereDuty | i), out.duty(i));
    }
    const Real e = out.x_d_m(i) > x_m(i) ? out.x_d_m(i) - x_m(i) : x_m(i) - out.x_d_m(i);
    if (e > config_.following_error_limit_m) {
      over = true;
      if (e > worst_m) {
        worst_m = e;
        worst_axis = static_cast<std::uint8_t>(i);
      }
    }
  }
  following_ticks_ = over ? following_ticks_ + (following_ticks_ < following_limit_ticks_ ? 1U : 0U) : 0U;
  if (following_ticks_ >= following_limit_ticks_) detect(Fault::FollowingError, worst_axis, worst_m);
}

void Supervisor::end_tick() {
  in_tick_ = false;
  last_active_ = active_;
  active_ = 0;
}

bool Supervisor::bucket_add(Real& bucket, Real amount) {
  bucket += amount;
  return bucket > config_.bucket_limit;
}

void Supervisor::check_link(const protocol::DecoderCounters& counters, std::uint64_t now_us) {
  const std::uint32_t bad = counters.dropped();
  if (!link_seen_) {
    link_seen_ = true;
    last_bad_frames_ = bad;
    last_frames_ok_ = counters.frames_ok;
    last_rx_us_ = now_us;
    last_link_check_us_ = now_us;
    return;
  }
  frame_bucket_ -= config_.bucket_leak_per_s * seconds_between(last_link_check_us_, now_us);
  if (frame_bucket_ < 0) frame_bucket_ = 0;
  last_link_check_us_ = now_us;
  if (bad > last_bad_frames_) {
    const std::uint32_t fresh = bad - last_bad_frames_;
    saturating_add(counters_.bad_frames, fresh);
    // At most limit + 1 per call: a burst latches, and the bucket stays
    // small enough to drain.
    const Real room = config_.bucket_limit + 1;
    const Real amount = static_cast<Real>(fresh) > room ? room : static_cast<Real>(fresh);
    if (bucket_add(frame_bucket_, amount)) detect(Fault::VisionBadFrames, 0xFF, frame_bucket_);
  }
  last_bad_frames_ = bad;
  if (counters.frames_ok != last_frames_ok_) last_rx_us_ = now_us;
  last_frames_ok_ = counters.frames_ok;
  if (driving_ && config_.host_silence_s > 0) {
    const Real silent_s = seconds_between(last_rx_us_, now_us);
    if (silent_s > config_.host_silence_s) detect(Fault::HostSilence, 0xFF, silent_s);
  }
}

bool Supervisor::check_float(Real v, std::uint8_t where) {
  if (is_computable(v)) return true;
  detect(Fault::NonFinite, where, v);
  return false;
}

Supervisor::Admission Supervisor::admit_measurement(const protocol::TrackerMeasurement& m, std::uint64_t now_us) {
  bool finite = true;
  for (std::size_t i = 0; i < 3; ++i) {
    finite = check_float(m.point[i], static_cast<std::uint8_t>(kWhereMeasurement | i)) && finite;
    finite = check_float(m.tangent[i], static_cast<std::uint8_t>(kWhereMeasurement | (3 + i))) && finite;
  }
  if ((m.flags & protocol::kHasHalfWidth) != 0) {
    finite = check_float(m.half_width, static_cast<std::uint8_t>(kWhereMeasurement | 6)) && finite;
  }
  if (!finite) {
    saturating_add(counters_.measurements_refused);
    return Admission::NotComputable;
  }
  if (have_measurement_) {
    sequence_bucket_ -= config_.bucket_leak_per_s * seconds_between(sequence_bucket_us_, now_us);
    if (sequence_bucket_ < 0) sequence_bucket_ = 0;
    sequence_bucket_us_ = now_us;
    const std::uint32_t ahead = m.sequence - last_sequence_;  // modulo 2^32: across the wrap
    if (ahead == 0 || ahead >= kHalfSequenceSpace) {
      // A duplicate (axis 0) or an old measurement (axis 1): never used.
      saturating_add(counters_.measurements_refused);
      if (bucket_add(sequence_bucket_, 1)) {
        detect(Fault::VisionSequence, ahead == 0 ? 0 : 1, static_cast<float>(m.sequence));
      }
      return ahead == 0 ? Admission::Duplicate : Admission::Old;
    }
    if (m.capture_time_us < last_capture_us_) {
      saturating_add(counters_.measurements_refused);
      detect(Fault::VisionTimestamp, 0xFF, static_cast<float>(last_capture_us_ - m.capture_time_us));
      return Admission::TimeBackwards;
    }
    if (ahead > 1) {
      // A gap (axis 2): the frames in between were lost. Admitted (it is the
      // newest), counted; a gap longer than the bucket latches at once.
      const std::uint32_t lost = ahead - 1;
      saturating_add(counters_.sequence_lost, lost);
      const Real room = config_.bucket_limit + 1;
      const Real amount = static_cast<Real>(lost) > room ? room : static_cast<Real>(lost);
      if (bucket_add(sequence_bucket_, amount)) detect(Fault::VisionSequence, 2, static_cast<float>(lost));
    }
  } else {
    sequence_bucket_us_ = now_us;
  }
  have_measurement_ = true;
  last_sequence_ = m.sequence;
  last_capture_us_ = m.capture_time_us;
  return Admission::Admitted;
}

bool Supervisor::check_path_point(const Vec3& p_m) {
  bool finite = true;
  for (int i = 0; i < 3; ++i) finite = check_float(p_m(i), static_cast<std::uint8_t>(kWherePath | i)) && finite;
  if (!finite) return false;
  if (in_box(p_m, config_.workspace_min_m, config_.workspace_max_m)) return true;
  for (int i = 0; i < 3; ++i) {
    if (p_m(i) < config_.workspace_min_m(i) || p_m(i) > config_.workspace_max_m(i)) {
      detect(Fault::PathInvalid, static_cast<std::uint8_t>(i), p_m(i));
      break;
    }
  }
  return false;
}

int Supervisor::check_path(const Path& path) {
  const std::size_t n = path.size() < path.capacity() ? path.size() : path.capacity();
  for (std::size_t i = 0; i < n; ++i) {
    if (!check_path_point(path.vertex(i))) return static_cast<int>(i);
  }
  return -1;
}

namespace {

// Checks n floats of a request; `index` counts the fields checked so far
// (FaultRecord::axis carries it modulo 16).
template <std::size_t N>
bool all_computable(const float (&v)[N], std::size_t& index, std::size_t& bad_index, float& bad_value) {
  bool ok = true;
  for (std::size_t i = 0; i < N; ++i, ++index) {
    if (!is_computable(v[i]) && ok) {
      ok = false;
      bad_index = index;
      bad_value = v[i];
    }
  }
  return ok;
}

}  // namespace

bool Supervisor::check_request(const protocol::ParamSet& m) {
  const std::size_t n = m.count < protocol::kMaxParamsPerMessage ? m.count : protocol::kMaxParamsPerMessage;
  for (std::size_t i = 0; i < n; ++i) {
    if (!check_float(m.entries[i].value, static_cast<std::uint8_t>(kWhereRequest | (i & 0x0FU)))) return false;
  }
  return true;
}

bool Supervisor::check_request(const protocol::TaskUpload& m, ParamKey* bad_key) {
  std::size_t index = 0;
  std::size_t bad_index = 0;
  float bad_value = 0;
  bool ok = true;
  // keys[i] names the i-th value checked, in the order checked.
  ParamKey keys[40] = {};
  std::size_t key_count = 0;
  auto name = [&keys, &key_count](ParamKey k, std::size_t n) {
    for (std::size_t i = 0; i < n && key_count < sizeof keys / sizeof keys[0]; ++i) keys[key_count++] = k;
  };
  switch (static_cast<protocol::TaskPart>(m.part)) {
    case protocol::TaskPart::Begin: {
      const float h[5] = {m.header.c, m.header.s1, m.header.s2, m.header.kappa, m.header.v_max};
      ok = all_computable(h, index, bad_index, bad_value);
      const ParamKey hk[5] = {ParamKey::C, ParamKey::S1, ParamKey::S2, ParamKey::Kappa, ParamKey::VMax};
      for (const ParamKey k : hk) name(k, 1);
      break;
    }
    case protocol::TaskPart::Segment: {
      const protocol::WireSegment& s = m.segment;
      const float scalars[10] = {s.c_tau,           s.k_d,          s.advance_radius_m,    s.advance_s_m,
                                 s.sphere_radius_m, s.k_c,          s.reference_speed_mps, s.slow_radius_m,
                                 s.slow_floor_mps,  s.tolerance_m};
      const ParamKey sk[10] = {ParamKey::CTau,          ParamKey::KD,         ParamKey::SwitchRadius,
                               ParamKey::SwitchS,       ParamKey::SphereRadius, ParamKey::KC,
                               ParamKey::ReferenceSpeed, ParamKey::SlowRadius, ParamKey::SlowFloor,
                               ParamKey::Tolerance};
      for (const ParamKey k : sk) name(k, 1);
      ok = all_computable(scalars, index, bad_index, bad_value);
      ok = all_computable(s.target, index, bad_index, bad_value) && ok;
      name(ParamKey::Target, 3);
      ok = all_computable(s.geometry, index, bad_index, bad_value) && ok;
      switch (static_cast<protocol::WireFixtureKind>(s.kind)) {
        case protocol::WireFixtureKind::Plane:
          name(ParamKey::PlanePoint, 3);
          name(ParamKey::PlaneNormal, 3);
          break;
        case protocol::WireFixtureKind::Tube:
          name(ParamKey::TubeRadius, 1);
          name(ParamKey::Epsilon, 1);
          name(ParamKey::Geometry, 4);
          break;
        case protocol::WireFixtureKind::Cone:
          name(ParamKey::ConeStart, 3);
          name(ParamKey::ConeAlphaDeg, 1);
          name(ParamKey::Epsilon, 1);
          name(ParamKey::Geometry, 1);
          break;
        default:
          name(ParamKey::Geometry, 6);
          break;
      }
      ok = all_computable(s.advance_center, index, bad_index, bad_value) && ok;
      name(ParamKey::SwitchCenter, 3);
      ok = all_computable(s.k_v, index, bad_index, bad_value) && ok;
      name(ParamKey::KV, 3);
      ok = all_computable(s.k_p, index, bad_index, bad_value) && ok;
      name(ParamKey::KP, 3);
      break;
    }
    case protocol::TaskPart::Vertices: {
      const std::size_t n =
          m.chunk_count < protocol::kMaxVerticesPerChunk ? m.chunk_count : protocol::kMaxVerticesPerChunk;
      for (std::size_t i = 0; i < n; ++i) ok = all_computable(m.vertices[i], index, bad_index, bad_value) && ok;
      break;
    }
    case protocol::TaskPart::Commit:
      break;
  }
  if (!ok) detect(Fault::NonFinite, static_cast<std::uint8_t>(kWhereRequest | (bad_index & 0x0FU)), bad_value);
  if (!ok && bad_key != nullptr && bad_index < key_count) *bad_key = keys[bad_index];
  return ok;
}

bool Supervisor::check_request(const protocol::CameraCalibration& m) {
  std::size_t index = 0;
  std::size_t bad_index = 0;
  float bad_value = 0;
  const float scale[1] = {m.metres_per_pixel};
  bool ok = all_computable(scale, index, bad_index, bad_value);
  ok = all_computable(m.rotation, index, bad_index, bad_value) && ok;
  ok = all_computable(m.offset_m, index, bad_index, bad_value) && ok;
  if (!ok) detect(Fault::NonFinite, static_cast<std::uint8_t>(kWhereRequest | (bad_index & 0x0FU)), bad_value);
  return ok;
}

}  // namespace vf::safety
