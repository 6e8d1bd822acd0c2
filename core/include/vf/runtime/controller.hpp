#pragma once
// The controller: one tick runs the pipeline of stages
//   1 sense -> 2 reference -> 3 fixture -> 4 command gate -> 5 servo
//   -> 6 actuation gate -> 7 PWM
// in that order, each stage once, and reports every stage into one
// StateRecord (what telemetry sends). The servo (stages 1, 5-7) runs every
// tick, at rate_hz; the reference and fixture stages (2's prediction, 3, 4)
// run every fixture_rate_divisor-th tick, and between those ticks the servo
// tracks the last command. The controller itself holds the run-state machine
// (next_state) and the order of the stages. It holds no heap and calls no
// transcendental function per tick: everything of that kind is computed at
// configuration time with + - * / and sqrt only, so a replay has the same
// bits on x86-64 and on a Cortex-M4F.
#include "vf/hal/motor_pwm.hpp"
#include "vf/progress_monitor.hpp"
#include "vf/runtime/fixture_stage.hpp"
#include "vf/runtime/reference_stage.hpp"
#include "vf/runtime/reply.hpp"
#include "vf/runtime/requests.hpp"
#include "vf/runtime/sensing.hpp"
#include "vf/runtime/servo.hpp"
#include "vf/safety/actuation_gate.hpp"
#include "vf/safety/command_gate.hpp"
#include "vf/safety/device_detector.hpp"
#include "vf/safety/link_detector.hpp"
#include "vf/safety/motion_detector.hpp"
#include "vf/safety/vision_detector.hpp"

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

// Everything the controller is configured with except the fixture. The
// controller keeps these; the fixture configuration (its task segments are
// the largest part of the configuration) is kept once, by the fixture it
// installs (Controller::fixture_config()).
struct ControllerSettings {
  Real rate_hz = 1000;  // the servo's rate: sensing, servo, gates and PWM
  // The reference and fixture stages run every fixture_rate_divisor-th
  // servo tick: 10 at 1 kHz is the paper's 100 Hz ("The control system
  // operated at 100 Hz", III-A). 1 runs everything at rate_hz.
  std::uint16_t fixture_rate_divisor = 1;
  SensingConfig sensing;
  ServoConfig servo;
  VisionMode vision_mode = VisionMode::Off;
  Real vision_timeout_s = 0.1F;       // about 3 frames at 30 Hz
  VisionPrediction vision_prediction;
  Real accumulate_spacing_m = 1e-4F;  // accumulate mode: closer points are skipped
  Real param_ramp_s = 0.05F;          // c, c_tau, k_d and scaling ramp over this time
  // Every 20th tick: 50 Hz at 1 kHz, 7.1 kB/s of Telemetry, which leaves a
  // 115,200-baud UART (11.5 kB/s) room for answers and fault reports.
  std::uint16_t telemetry_decimation = 20;
  safety::SafetyConfig safety;  // the detectors' and gates' thresholds (docs/safety.md)
  ProgressMonitorConfig progress;  // no silent stall; stall_time_s = 0: off
};

struct ControllerConfig : ControllerSettings {
  // The fixture before any task upload (kind None: isotropic v = c f).
  // control_period_s is overwritten with the fixture stage's period,
  // fixture_rate_divisor / rate_hz.
  FixtureConfig fixture;
};

ConfigError check(const ControllerConfig& c);
// The fixture stage's period, fixture_rate_divisor / rate_hz.
Real fixture_period_s(const ControllerConfig& c);

struct StateRecord {
  std::uint32_t tick = 0;
  std::uint64_t time_us = 0;
  RunState run_state = RunState::Idle;
  std::uint32_t faults = 0;       // latched
  std::uint32_t new_faults = 0;   // latched at this tick
  SensedState sensed;             // stage 1 (torque_nm is 0: no stage uses the torque)
  ReferenceState reference;       // stage 2
  bool fixture_ran = false;       // stages 2-4 ran at this tick (else the last command is held)
  FixtureOutput fixture;          // stage 3, as the fixture gave it
  Vec3 v_command_mps = Vec3::Zero();  // after the gates (4, 6): the servo's v_d
  ServoOutput servo;              // stage 5
  Vec3 duty = Vec3::Zero();       // what was written to the PWM
  bool motors_enabled = false;
  bool brake = true;
  safety::Reaction reaction = safety::Reaction::None;  // of the latched faults
  bool stalled = false;           // running, and no task progress for progress.stall_time_s
};

// Every change of the run state, in one place: what happens to state `s`
// on event `e`. after_tare is where a tare ends (Running after Start).
enum class RunEvent : std::uint8_t { FaultLatched, TareDone, Start, Stop, Tare, ClearFault };
RunState next_state(RunState s, RunEvent e, RunState after_tare);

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

  // Requests, between ticks (from the host link, the simulator or a test).
  Reply command(RunCommand c);
  Reply set_params(const ParamRequest& r);
  // A task arrives in parts: begin_task() ends the current one (the path
  // buffer is then written in place, so only while the robot does not
  // move), commit_task() installs the whole configuration once every vertex
  // of the path is inside the workspace.
  Reply begin_task();
  Reply commit_task(const FixtureConfig& config);
  Reply measurement(const VisionSample& m, std::uint64_t now_us);
  Reply camera(const CameraCalibration& c);
  // The host link's decoder totals, once per tick before it (the link
  // detector: bad frames, host silence).
  void check_link(std::uint32_t bad_frames, std::uint32_t frames_ok, std::uint64_t now_us);
  // Running or taring: the robot may move, so no task and no reconfiguration.
  bool busy() const { return state_.run_state == RunState::Running || state_.run_state == RunState::Taring; }

  const StateRecord& state() const { return state_; }
  // The configuration's settings; its fixture is fixture_config().
  const ControllerSettings& config() const { return config_; }
  Real period_s() const { return period_s_; }
  Real fixture_period_s() const { return fixture_period_s_; }
  const FixtureConfig& fixture_config() const { return fixture_.config(); }
  // Where a task upload writes its segments (TaskLoader): the fixture's own
  // storage, which begin_task() frees (the current task ends there) and
  // commit_task() or configure() overwrite whole.
  TaskConfig& task_upload_storage() { return fixture_.task_storage(); }
  const ReferenceStage& reference() const { return reference_; }
  const Path& path() const { return path_; }
  // The fault latch every detector feeds; a request's translator (the host
  // link) reports the values it could not compute with into it.
  safety::FaultLatch& faults() { return faults_; }
  const safety::FaultLatch& faults() const { return faults_; }
  const safety::DeviceDetector& device_detector() const { return device_detector_; }
  const safety::VisionDetector& vision_detector() const { return vision_detector_; }
  const safety::LinkDetector& link_detector() const { return link_detector_; }

 private:
  void install_fixture(const FixtureConfig& config);
  void on_event(RunEvent e);
  void on_faults();
  Reply check_param(const ParamChange& c) const;
  void apply_param(const ParamChange& c, FixtureConfig& target);
  ReferenceConfig reference_config() const;

  Path& path_;
  ClosestPointTracker& tracker_;
  ControllerSettings config_;
  Real period_s_ = 0.001F;          // the servo's
  Real fixture_period_s_ = 0.001F;  // the fixture stage's
  // The stages, in the order of the tick.
  Sensing sensing_;
  ReferenceStage reference_;
  FixtureStage fixture_;
  safety::CommandGate command_gate_;
  JointServo servo_;
  // The detectors and the latch they feed.
  safety::FaultLatch faults_;
  safety::DeviceDetector device_detector_;
  safety::MotionDetector motion_detector_;
  safety::VisionDetector vision_detector_;
  safety::LinkDetector link_detector_;
  bool task_ready_ = true;
  RunState after_tare_ = RunState::Idle;
  ProgressMonitor progress_;
  std::uint16_t fixture_phase_ = 0;  // servo ticks since the last fixture tick
  bool driving_ = false;             // the motors were on at the start of the last tick
  // The force ADC's codes, read into in place each tick; channels the driver
  // does not fill stay 0.
  std::int32_t force_codes_[kMaxForceChannels] = {};
  StateRecord state_;
};

}  // namespace vf::runtime
