#pragma once
// The controller: one tick reads the devices and runs
//   sense -> vision -> fixture (with scaling) -> servo -> PWM,
// reporting every stage into one StateRecord (what telemetry sends). It holds
// no heap and calls no transcendental function per tick: everything of that
// kind is computed at configuration time with + - * / and sqrt only, so a
// replay has the same bits on x86-64 and on a Cortex-M4F.
#include "vf/fixture.hpp"
#include "vf/progress_monitor.hpp"
#include "vf/hal/motor_pwm.hpp"
#include "vf/runtime/reply.hpp"
#include "vf/runtime/sensing.hpp"
#include "vf/runtime/servo.hpp"
#include "vf/runtime/task_loader.hpp"
#include "vf/runtime/vision.hpp"
#include "vf/safety/supervisor.hpp"
#include "vf/vision_prediction.hpp"

namespace vf::runtime {

enum class RunState : std::uint8_t {
  Idle = 0,     // motors disabled, brake on
  Taring = 1,   // measuring the force bias; motors disabled, brake on
  Running = 2,  // the fixture drives the servo
  Fault = 3,    // latched until ClearFault; motors disabled, brake on
};
const char* run_state_name(RunState s);

// Latched fault bits: the supervisor's table (vf/safety/faults.hpp); the
// first five are named here for the runtime's own checks.
enum FaultBit : std::uint32_t {
  kFaultEncoder = safety::fault_bit(safety::Fault::Encoder),
  kFaultForceSaturated = safety::fault_bit(safety::Fault::ForceSaturated),
  kFaultForceTimeout = safety::fault_bit(safety::Fault::ForceTimeout),
  kFaultNonFinite = safety::fault_bit(safety::Fault::NonFinite),
  kFaultWatchdogReset = safety::fault_bit(safety::Fault::WatchdogReset),
};
constexpr std::size_t kFaultBitCount = safety::kFaultCount;
const char* fault_name(std::size_t bit);

constexpr Real kMinRateHz = 100;    // the paper's control rate
constexpr Real kMaxRateHz = 10000;

// Beyond the paper, VisionMode::Paper only. Both false is the
// paper's scheme: the latest measurement acts as p(s_hat), delta_p as if it
// were current.
struct VisionPrediction {
  // Moves the measurement to the present: the tool's position at capture
  // (PositionHistory) places it, and every tick the closest point of the
  // measured local path (tangent + curvature) to the newest encoder position
  // gives p(s_hat) of eq. (12), at most max_shift_m along the path.
  bool latency_compensation = true;
  // Turns delta_p of eq. (13) ahead by the path's turn over |v| lead_time_s.
  bool curvature_feed_forward = true;
  Real max_shift_m = 2e-3F;   // about 0.1 s of motion at 10 mm/s (latency + one frame + margin)
  // vfsim compare (docs/benchmarks.md): 0.005 s is the best of 0.005 to
  // 0.04 s at 10 mm/s; longer leads turn the tracker's tangent noise into
  // error.
  Real lead_time_s = 0.005F;
  // vf::CurvatureEstimator: the shortest baseline between the measurements
  // differenced, and the weight of each new estimate. vfsim compare at
  // 10 mm/s (frames 0.33 mm apart): 0.3 mm and 0.8 give a mean-error ratio
  // of 0.627, against 0.675 with 0.5 mm and 0.5 and 0.771 with 1 mm and 0.5.
  Real curvature_min_baseline_m = 0.3e-3F;
  Real curvature_smoothing = 0.8F;
  Real max_curvature_per_m = 500.0F;  // a 2 mm radius: tighter is taken as noise
  // How the tracker formed its base-frame point: from the image offset plus
  // the tool position when it sent the point (a tracker that knows only
  // the robot's current position, as host_sim's does), or plus the position
  // at capture. The tracker's capture clock is taken as this node's clock
  // (one clock in the simulator; a real system must synchronise them).
  bool point_uses_position_at_receipt = true;
};

struct ControllerConfig {
  Real rate_hz = 1000;
  SensingConfig sensing;
  ServoConfig servo;
  // The fixture before any task upload (kind None: isotropic v = c f).
  // control_period_s is overwritten with 1 / rate_hz.
  FixtureConfig fixture;
  VisionMode vision_mode = VisionMode::Off;
  Real vision_timeout_s = 0.1F;       // about 3 frames at 30 Hz
  VisionPrediction vision_prediction;
  Real accumulate_spacing_m = 1e-4F;  // accumulate mode: closer points are skipped
  Real param_ramp_s = 0.05F;          // c, c_tau, k_d and scaling ramp over this time
  // Every 20th tick: 50 Hz at 1 kHz, 7.1 kB/s of Telemetry, which leaves a
  // 115,200-baud UART (11.5 kB/s) room for answers and fault reports.
  std::uint16_t telemetry_decimation = 20;
  safety::SafetyConfig safety;  // the supervisor's thresholds (docs/safety.md)
  ProgressMonitorConfig progress;  // no silent stall; stall_time_s = 0: off
};

ConfigError check(const ControllerConfig& c);

struct StateRecord {
  std::uint32_t tick = 0;
  std::uint64_t time_us = 0;
  RunState run_state = RunState::Idle;
  std::uint32_t faults = 0;       // latched
  std::uint32_t new_faults = 0;   // latched at this tick
  SensedState sensed;
  VisionMeasurement vision;       // the latest measurement, base frame
  Real vision_age_s = 0;
  bool vision_stale = true;
  FixtureOutput fixture;          // after scaling (v is the servo's v_d while running)
  ServoOutput servo;
  Vec3 duty = Vec3::Zero();       // what was written to the PWM
  bool motors_enabled = false;
  bool brake = true;
  std::uint32_t path_vertices = 0;
  std::uint32_t path_full_drops = 0;  // accumulate mode: points refused by a full path
  safety::Reaction reaction = safety::Reaction::None;  // of the latched faults
  bool stalled = false;  // running, and no task progress for progress.stall_time_s
};

class Controller {
 public:
  Controller(Path& path, ClosestPointTracker& tracker);
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // Checks and applies a configuration (only while not Running). A watchdog
  // reset latches kFaultWatchdogReset.
  ConfigError configure(const ControllerConfig& config, bool watchdog_reset = false);

  void tick(hal::Encoders& encoders, hal::ForceAdc& force, hal::MotorPwm& motors,
            std::uint64_t now_us);

  // Requests (from the host link or a test).
  Reply command(std::uint8_t code);
  Reply set_params(const protocol::ParamSet& m);
  Reply task(const protocol::TaskUpload& m);
  Reply measurement(const protocol::TrackerMeasurement& m, std::uint64_t now_us);
  Reply camera(const protocol::CameraCalibration& m);

  const StateRecord& state() const { return state_; }
  const ControllerConfig& config() const { return config_; }
  Real period_s() const { return period_s_; }
  const FixtureConfig& fixture_config() const { return fixture_.config(); }
  const Path& path() const { return path_; }
  safety::Supervisor& supervisor() { return supervisor_; }
  const safety::Supervisor& supervisor() const { return supervisor_; }

 private:
  void install_fixture(const FixtureConfig& config);
  void advance_ramp();
  // k_d can ramp while running only where rebuilding the fixture loses no
  // state: curve, tube and plane without fine positioning.
  bool k_d_live() const;
  FixtureOutput paper_step(const FixtureInput& in, const Vec3& v_mps);
  void take_measurement_for_prediction();
  void latch(std::uint32_t bits);
  Reply check_param(const protocol::ParamEntry& e) const;
  void apply_param(const protocol::ParamEntry& e, FixtureConfig& target);

  Path& path_;
  ClosestPointTracker& tracker_;
  ControllerConfig config_;
  Real period_s_ = 0.001F;
  Sensing sensing_;
  JointServo servo_;
  VisionInput vision_;
  TaskLoader loader_;
  VirtualFixture fixture_;
  safety::Supervisor supervisor_;
  bool task_ready_ = true;
  RunState after_tare_ = RunState::Idle;
  // Bumpless parameter ramp: admittance and scaling move linearly from
  // ramp_from_ to ramp_to_ over ramp_ticks_.
  Admittance ramp_from_a_, ramp_to_a_;
  Scaling ramp_from_s_, ramp_to_s_;
  Real ramp_from_k_d_ = 0, ramp_to_k_d_ = 0;
  std::uint32_t ramp_ticks_ = 0;
  std::uint32_t ramp_done_ = 0;
  StateRecord state_;
  // Vision prediction.
  PositionHistory history_;
  CurvatureEstimator curvature_;
  LocalPath local_path_;
  bool local_path_valid_ = false;
  ProgressMonitor progress_;
};

}  // namespace vf::runtime
