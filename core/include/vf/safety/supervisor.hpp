#pragma once
// The safety supervisor. It watches every input and output of the
// control tick, latches faults (faults.hpp), and decides the reaction the
// Controller applies before anything reaches the PWM: zero velocity and
// hold, or for severe faults motors disabled and brake on. A fault stays
// latched until an explicit ClearFault; the clear is evaluated once, at the
// end of the next tick, and succeeds only when that tick's data were fresh
// and valid (no detector active). It never recovers on its own.
//
// No heap, no float-to-double promotion, and every loop is bounded by a
// compile-time size (axes, force channels, message fields, path capacity).
#include "vf/parameters.hpp"
#include "vf/path.hpp"
#include "vf/protocol/frame.hpp"
#include "vf/protocol/messages.hpp"
#include "vf/runtime/config_error.hpp"
#include "vf/runtime/sensing.hpp"
#include "vf/runtime/servo.hpp"
#include "vf/safety/faults.hpp"
#include "vf/types.hpp"

namespace vf::safety {

using runtime::ConfigError;

// A value this large cannot be computed with: its square overflows binary32
// (sqrt(FLT_MAX) is about 1.8e19), so a norm or a dot product becomes inf.
// The supervisor treats it like inf (Fault::NonFinite).
constexpr Real kMaxComputable = 1.0e18F;
inline bool is_computable(Real x) { return is_finite(x) && x < kMaxComputable && x > -kMaxComputable; }
inline bool is_computable(const Vec3& v) {
  return is_computable(v.x()) && is_computable(v.y()) && is_computable(v.z());
}

enum class VisionSafeMode : std::uint8_t {
  Stop = 0,           // stale vision: Reaction::Hold (v = 0)
  IsotropicSlow = 1,  // stale vision: Reaction::IsotropicSlow
};

// Every threshold of the supervisor. docs/safety.md justifies each default.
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

// Where and what, for one latched fault (FaultReport's tick, axis, value).
struct FaultRecord {
  std::uint32_t tick = 0;    // the tick that detected it (or, between ticks, the next one)
  std::uint8_t axis = 0xFF;  // axis or channel, 0xFF when not specific
  float value = 0;           // the offending value (a count, a time, a coordinate)
};

struct SafetyCounters {
  std::uint32_t detections[kFaultCount] = {};  // every detection, latched or not
  std::uint32_t clears_requested = 0;
  std::uint32_t clears_refused = 0;            // the next tick's data were not fresh and valid
  std::uint32_t measurements_refused = 0;      // duplicates, old, backwards, non-finite
  std::uint32_t sequence_lost = 0;             // measurement numbers skipped over
  std::uint32_t bad_frames = 0;                // decoder error counters, summed
};

class Supervisor {
 public:
  // period_s: the tick's (the servo's); command_period_s: the period of
  // the commands filter_command sees (the fixture stage's).
  ConfigError configure(const SafetyConfig& config, Real period_s, Real command_period_s);
  const SafetyConfig& config() const { return config_; }

  // --- The tick, in this order -----------------------------------------
  // Clock backwards and loop overrun (while driving).
  void begin_tick(std::uint32_t tick, std::uint64_t now_us, bool driving);
  // Force codes at a rail, out of range or frozen, and the HAL status bits.
  void check_devices(std::uint8_t encoder_status, const std::int32_t (&codes)[runtime::kMaxForceChannels],
                     std::uint8_t force_channels, std::uint8_t force_status, bool driving);
  // Non-finite position, velocity or force; encoder jump; workspace exit.
  void check_sensed(const runtime::SensedState& s);
  // True when vision is stale: never received, or older than
  // min(timeout_s, vision_stale_frames intervals). A valid measurement that
  // goes stale latches Fault::VisionStale (only called when vision is used).
  bool check_vision(bool valid, std::uint64_t received_us, std::uint64_t now_us, Real timeout_s);
  // Checks the fixture's command (non-finite, velocity, acceleration) and
  // returns what may be executed: zero when a check failed, and at the
  // workspace boundary without its outward components.
  // f_n is the force the fixture was given: a wall-filtered command that
  // would oppose it holds still instead (docs/fuzzing.md, "Passivity").
  Vec3 filter_command(const Vec3& v_mps, const Vec3& x_m, const Vec3& f_n);
  // Only the workspace wall of filter_command, for a held command (the
  // ticks between fixture ticks).
  Vec3 workspace_wall(const Vec3& v_mps, const Vec3& x_m, const Vec3& f_n) const;
  // The command of a safe reaction: isotropic slow (v = c f, |v| at most
  // slow_speed_mps and the fixture's v_max_mps, whichever is lower) for
  // Reaction::IsotropicSlow, zero for anything else.
  Vec3 safe_command(Reaction r, const Vec3& f_n, Real c, Real v_max_mps) const;
  // The fixture's safe mode while vision is stale (SafetyConfig).
  Reaction vision_reaction() const;
  // Non-finite duty, following error.
  void check_servo(const runtime::ServoOutput& out, const Vec3& x_m);
  // Closes the tick: what fired in it decides whether a clear may succeed.
  void end_tick();

  // --- Events between ticks --------------------------------------------
  // The host decoder's counters, once per tick: bad frames (leaky bucket)
  // and host silence (frames_ok stops growing while driving).
  void check_link(const protocol::DecoderCounters& counters, std::uint64_t now_us);
  // A tracker measurement before it is used: refused when a field is not
  // computable, it is a duplicate or older than the last, or its capture
  // time went backwards. A gap is admitted and counted.
  enum class Admission : std::uint8_t { Admitted, NotComputable, Duplicate, Old, TimeBackwards };
  Admission admit_measurement(const protocol::TrackerMeasurement& m, std::uint64_t now_us);
  // A path point (a converted measurement) inside the workspace? Latches
  // Fault::PathInvalid when not.
  bool check_path_point(const Vec3& p_m);
  // Every vertex of a committed task path; returns the index of the first
  // bad vertex, or -1.
  int check_path(const Path& path);
  // Any non-finite float in a request latches Fault::NonFinite; returns
  // false then (the request is refused).
  bool check_request(const protocol::ParamSet& m);
  // A TaskUpload part; `bad_key`, when given, is set to the key of the
  // first value that is not computable (vf/parameters.hpp).
  bool check_request(const protocol::TaskUpload& m, ParamKey* bad_key = nullptr);
  bool check_request(const protocol::CameraCalibration& m);

  // Latches a past event reported from outside (the watchdog reset at
  // start); it does not count as a detector firing on this tick's data.
  void latch(Fault f, std::uint8_t axis = 0xFF, float value = 0);
  // ClearFault: clears every latched fault when no detector fired in the
  // last completed tick or since; false (nothing cleared) otherwise. Either
  // way the measurement sequence starts anew (a restarted tracker numbers
  // its frames from anywhere), so a refused clear can succeed once fresh
  // measurements arrive.
  bool request_clear();
  // Forgets the history (after a reconfiguration); keeps latched faults.
  void reset_history();

  std::uint32_t latched() const { return latched_; }
  // Bits latched since the last take_new_faults() (one per tick).
  std::uint32_t take_new_faults();
  // Detectors that fired in the last completed tick or since.
  std::uint32_t active() const { return active_ | last_active_; }
  Reaction reaction() const;
  bool vision_stale() const { return vision_stale_; }
  const FaultRecord& record(Fault f) const { return records_[fault_index(f)]; }
  const FaultRecord& record(std::size_t index) const { return records_[index < kFaultCount ? index : 0]; }
  const SafetyCounters& counters() const { return counters_; }

 private:
  void detect(Fault f, std::uint8_t axis, float value);
  bool bucket_add(Real& bucket, Real amount);
  bool check_float(Real v, std::uint8_t where);

  SafetyConfig config_;
  Real period_s_ = 0.001F;
  Real command_period_s_ = 0.001F;
  std::uint32_t tick_ = 0;
  bool in_tick_ = false;
  std::uint32_t latched_ = 0;
  std::uint32_t new_ = 0;
  std::uint32_t active_ = 0;       // detectors that fired since the last end_tick()
  std::uint32_t last_active_ = 0;  // ... in the last completed tick
  FaultRecord records_[kFaultCount];
  SafetyCounters counters_;

  // Timing.
  bool have_tick_time_ = false;
  std::uint64_t last_tick_us_ = 0;
  // Force.
  bool have_codes_ = false;
  std::int32_t last_codes_[runtime::kMaxForceChannels] = {};
  std::uint32_t stuck_ticks_ = 0;
  std::uint32_t stuck_limit_ticks_ = 0;
  // Position.
  bool have_x_ = false;
  Vec3 last_x_ = Vec3::Zero();
  bool outside_ = false;
  // Command.
  bool have_command_ = false;
  Vec3 last_command_ = Vec3::Zero();
  // Servo.
  std::uint32_t following_ticks_ = 0;
  std::uint32_t following_limit_ticks_ = 1;
  // Vision.
  bool vision_was_valid_ = false;
  bool vision_stale_ = true;
  std::uint64_t last_received_us_ = 0;
  Real interval_s_ = 0;  // running estimate of the frame interval
  bool have_measurement_ = false;
  std::uint32_t last_sequence_ = 0;
  std::uint64_t last_capture_us_ = 0;
  Real sequence_bucket_ = 0;
  std::uint64_t sequence_bucket_us_ = 0;
  // Link.
  bool link_seen_ = false;
  std::uint32_t last_bad_frames_ = 0;
  std::uint32_t last_frames_ok_ = 0;
  std::uint64_t last_rx_us_ = 0;
  std::uint64_t last_link_check_us_ = 0;
  Real frame_bucket_ = 0;
  bool driving_ = false;
};

}  // namespace vf::safety
