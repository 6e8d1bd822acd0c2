#include "vf/runtime/controller.hpp"

#include <cmath>

namespace vf::runtime {

const char* run_state_name(RunState s) {
  switch (s) {
    case RunState::Idle: return "idle";
    case RunState::Taring: return "taring";
    case RunState::Running: return "running";
    case RunState::Fault: return "fault";
  }
  return "unknown";
}

const char* fault_name(std::size_t bit) { return safety::fault_name(bit); }

RunState next_state(RunState s, RunEvent e, RunState after_tare) {
  switch (e) {
    case RunEvent::FaultLatched: return RunState::Fault;
    case RunEvent::TareDone: return s == RunState::Taring ? after_tare : s;
    case RunEvent::Start:
    case RunEvent::Tare: return s == RunState::Fault ? s : RunState::Taring;
    case RunEvent::Stop: return s == RunState::Fault ? s : RunState::Idle;
    case RunEvent::ClearFault: return s == RunState::Fault ? RunState::Idle : s;
  }
  return RunState::Fault;  // unreachable for a valid event; the safe answer otherwise
}

Real fixture_period_s(const ControllerConfig& c) { return static_cast<Real>(c.fixture_rate_divisor) / c.rate_hz; }

ConfigError check(const ControllerConfig& c) {
  if (!param_ok(ParamKey::RateHz, c.rate_hz)) return table_error(ParamKey::RateHz);
  if (!param_ok(ParamKey::FixtureRateDivisor, static_cast<Real>(c.fixture_rate_divisor))) {
    return table_error(ParamKey::FixtureRateDivisor);
  }
  ConfigError e = check(c.sensing);
  if (!e.ok()) return e;
  e = check(c.servo);
  if (!e.ok()) return e;
  FixtureConfig fixture = c.fixture;
  fixture.control_period_s = fixture_period_s(c);
  const ConfigProblem p = check_fixture_config(fixture);
  if (!p.ok()) return ConfigError::at(p.key, p.problem, p.segment);
  // The paper's vision mode measures p(s_hat) and delta_p of a curve
  // (II-B1): only the fixtures that follow one can use them.
  if (c.vision_mode == VisionMode::Paper && c.fixture.kind != FixtureKind::Curve &&
      c.fixture.kind != FixtureKind::Tube) {
    return ConfigError::at("fixture.kind", "must be curve or tube with vision_mode paper");
  }
  const VisionPrediction& vp = c.vision_prediction;
  const RowValue scalars[] = {
      {ParamKey::VisionMode, static_cast<Real>(static_cast<std::uint8_t>(c.vision_mode))},
      {ParamKey::VisionTimeoutS, c.vision_timeout_s},
      {ParamKey::AccumulateSpacingM, c.accumulate_spacing_m},
      {ParamKey::ParamRampS, c.param_ramp_s},
      {ParamKey::MaxShiftM, vp.max_shift_m},
      {ParamKey::LeadTimeS, vp.lead_time_s},
      {ParamKey::CurvatureMinBaselineM, vp.curvature_min_baseline_m},
      {ParamKey::MaxCurvaturePerM, vp.max_curvature_per_m},
      {ParamKey::CurvatureSmoothing, vp.curvature_smoothing},
      {ParamKey::TelemetryDecimation, static_cast<Real>(c.telemetry_decimation)},
      {ParamKey::StallTimeS, c.progress.stall_time_s},
      {ParamKey::MinProgressM, c.progress.min_progress_m},
  };
  e = check_rows(scalars);
  if (!e.ok()) return e;
  return safety::check(c.safety);
}

ReferenceConfig Controller::reference_config() const {
  return {config_.vision_mode, config_.vision_timeout_s, config_.vision_prediction, config_.accumulate_spacing_m};
}

Controller::Controller(Path& path, ClosestPointTracker& tracker)
    : path_(path), tracker_(tracker), reference_(path), fixture_(path, tracker) {
  (void)configure(ControllerConfig());
}

ConfigError Controller::configure(const ControllerConfig& config, bool watchdog_reset) {
  if (busy()) return ConfigError::at("controller", "cannot be reconfigured while running");
  const ConfigError e = check(config);
  if (!e.ok()) return e;
  config_ = static_cast<const ControllerSettings&>(config);
  period_s_ = 1 / config.rate_hz;
  fixture_period_s_ = runtime::fixture_period_s(config);
  (void)sensing_.configure(config.sensing, period_s_);
  // No stage uses the torque: not estimated (StateRecord::sensed.torque_nm
  // stays 0), which saves a third of the calibration product per tick.
  sensing_.set_torque_estimate(false);
  (void)servo_.configure(config.servo, period_s_);
  faults_.configure(config.safety.vision_safe_mode);
  device_detector_.configure(config.safety, period_s_);
  motion_detector_.configure(config.safety, period_s_);
  vision_detector_.configure(config.safety, period_s_);
  link_detector_.configure(config.safety);
  command_gate_.configure(config.safety, fixture_period_s_);
  install_fixture(config.fixture);
  reference_.configure(reference_config());
  progress_ = ProgressMonitor(config.progress);
  fixture_phase_ = 0;
  task_ready_ = true;
  if (watchdog_reset) {
    faults_.report(safety::Fault::WatchdogReset);
    state_.faults = faults_.latched();
  }
  return e;
}

void Controller::install_fixture(const FixtureConfig& config) { fixture_.install(config, fixture_period_s_); }

void Controller::on_event(RunEvent e) { state_.run_state = next_state(state_.run_state, e, after_tare_); }

void Controller::on_faults() {
  if (faults_.latched() != 0) on_event(RunEvent::FaultLatched);
}

void Controller::tick(hal::Encoders& encoders, hal::ForceAdc& force, hal::MotorPwm& motors,
                      std::uint64_t now_us) {
  StateRecord& s = state_;
  ++s.tick;
  s.time_us = now_us;
  // The detectors watch every stage from here on; the motors are "driving"
  // when they were enabled after the last tick.
  const bool driving = s.motors_enabled;
  driving_ = driving;
  faults_.begin_tick(s.tick);
  device_detector_.check_timing(now_us, driving, faults_);
  if (!driving) {
    // The next drive starts from rest: no command, no following history.
    command_gate_.at_rest();
    motion_detector_.at_rest();
  }

  // 1. Sense: each device is read once; the device and motion detectors
  // check what was read and what it became.
  std::uint32_t counts[kAxisCount] = {0, 0, 0};
  std::int32_t (&codes)[kMaxForceChannels] = force_codes_;
  const std::uint8_t encoder_status = encoders.read(counts);
  const std::uint8_t force_status = force.read(codes);
  sensing_.update(counts, encoders.counter_bits(), encoder_status, codes, force_status, s.sensed);
  const SensedState& sensed = s.sensed;
  device_detector_.check_devices(encoder_status, codes, config_.sensing.force_channels, force_status, driving,
                                 faults_);
  motion_detector_.check_sensed(sensed.x_m, sensed.v_mps, sensed.f_n, faults_);

  // 2. Reference: vision's age and staleness every tick (the vision
  // detector), the reference itself at fixture ticks (below).
  reference_.observe(now_us, sensed, vision_detector_, faults_, s.reference);

  // The fixture rate: every fixture_rate_divisor-th tick, counted from the
  // tick that starts Running.
  on_faults();
  const bool running = s.run_state == RunState::Running;
  if (!running) fixture_phase_ = 0;
  const bool fixture_tick = fixture_phase_ == 0;
  s.fixture_ran = running && fixture_tick;
  if (running) fixture_phase_ = fixture_phase_ + 1 == config_.fixture_rate_divisor ? 0 : fixture_phase_ + 1;
  if (fixture_tick) fixture_.advance_ramp();
  const Real c = fixture_.config().admittance.c;
  const Real v_max = fixture_.config().scaling.v_max;
  const bool stale = reference_.vision_used() && s.reference.vision_stale;
  const bool outside = motion_detector_.outside();

  // 3. Fixture and 4. command gate, at fixture ticks and only while
  // running: the fixture has state (fine positioning, task progress) that
  // must follow the commands actually executed. v is the command as it goes
  // through the gates; between fixture ticks it is the last one, held.
  Vec3 v = running ? s.v_command_mps : Vec3::Zero();
  if (s.fixture_ran) {
    const FixtureInput in{sensed.x_m, sensed.f_n};
    if (reference_.from_path()) {
      fixture_.run(in, s.fixture);
    } else {
      fixture_.run(in, reference_.at(sensed.x_m, sensed.v_mps), s.fixture);
    }
  } else if (fixture_tick) {
    s.fixture = FixtureOutput();
  }
  if (running) {
    // A fixture tick gates the fixture's new command; between fixture ticks
    // the servo tracks the last one. Either way stale (or no) vision takes
    // the vision safe mode, stop or isotropic-slow, at once.
    if (s.fixture_ran) v = s.fixture.v;
    if (stale) v = command_gate_.safe_command(faults_.reaction_of(safety::Fault::VisionStale), sensed.f_n, c, v_max);
    // A new command: non-finite, velocity and acceleration limits, and the
    // workspace wall; a held one: the wall.
    v = s.fixture_ran ? command_gate_.filter(v, sensed.x_m, sensed.f_n, outside, faults_)
                      : command_gate_.wall(v, sensed.x_m, sensed.f_n, outside);
    on_faults();
  }

  // No silent stall: a notice, not a fault (the command is untouched). Off
  // (stall_time_s 0, set only by configure(), which starts a new monitor),
  // it never reports a stall, so its measure is not taken.
  if (!running) progress_.reset();
  s.stalled = running && config_.progress.stall_time_s > 0 && progress_.update(progress_.measure(fixture_.config(), s.fixture, sensed.x_m, sensed.v_mps,
                                                            config_.vision_mode != VisionMode::Paper, period_s_),
                                          period_s_, s.fixture.reached);

  // 6. Actuation gate (it decides whether the servo drives): a latched
  // fault holds (zero velocity, or isotropic slow) with the servo if the
  // motors are on, or disables them.
  const safety::Reaction reaction = faults_.reaction();
  const safety::Actuation act = safety::actuation(s.run_state == RunState::Running, s.run_state == RunState::Fault,
                                                  running, s.motors_enabled, reaction);
  if (act.hold) v = command_gate_.safe_command(reaction, sensed.f_n, c, v_max);
  s.v_command_mps = v;
  Vec3 duty = Vec3::Zero();
  bool drive = act.drive;
  // 5. Servo (eq. (16)); a severe fault it reveals has the gate's last word.
  if (drive) {
    servo_.step(v, sensed.x_m, sensed.v_mps, s.servo);
    motion_detector_.check_servo(s.servo.duty, s.servo.x_d_m, sensed.x_m, faults_);
    on_faults();
    drive = faults_.reaction() != safety::Reaction::Disable;
    if (drive) duty = s.servo.duty;
  }
  if (!drive) {
    servo_.reset(sensed.x_m);  // enabling later starts without a bump
    s.servo = servo_.last();
  }
  if (s.run_state == RunState::Taring) fixture_.prime(sensed.x_m);
  if (s.run_state == RunState::Taring && !sensing_.taring()) {
    if (after_tare_ == RunState::Running && faults_.latched() == 0) fixture_.reset();
    on_event(RunEvent::TareDone);
  }

  // 7. PWM: the duty first, then enable (or the other way round when
  // stopping).
  const bool enable = drive;
  const float pwm[kAxisCount] = {duty.x(), duty.y(), duty.z()};
  if (!enable) motors.set_enabled(false);
  motors.write(pwm);
  motors.set_brake(!enable);
  if (enable) motors.set_enabled(true);
  s.duty = duty;
  s.motors_enabled = enable;
  s.brake = !enable;
  s.reaction = faults_.reaction();
  faults_.end_tick();
  s.faults = faults_.latched();
  s.new_faults = faults_.take_new_faults();
}

Reply Controller::command(RunCommand c) {
  const RunState rs = state_.run_state;
  switch (c) {
    case RunCommand::Start:
      if (rs == RunState::Fault || faults_.latched() != 0) return Reply::nack(Refusal::Faulted);
      if (rs == RunState::Running || rs == RunState::Taring) return Reply::ack();
      if (!task_ready_) return Reply::nack(Refusal::NoTask);
      sensing_.start_tare();  // tare at start: the hand is off the handle
      after_tare_ = RunState::Running;
      on_event(RunEvent::Start);
      return Reply::ack();
    case RunCommand::Stop:
      on_event(RunEvent::Stop);
      // A fault that holds the position keeps the motors on only while they
      // were on: Stop ends the hold at the next tick (motors off, brake on),
      // even while the fault cannot be cleared.
      state_.motors_enabled = false;
      return Reply::ack();
    case RunCommand::Tare:
      if (rs == RunState::Fault) return Reply::nack(Refusal::Faulted);
      if (rs != RunState::Taring) after_tare_ = rs;
      sensing_.start_tare();
      on_event(RunEvent::Tare);
      return Reply::ack();
    case RunCommand::ClearFault:
      // A restarted tracker numbers its frames from anywhere, and the link's
      // bucket starts empty: whether or not the clear succeeds, so that a
      // refused clear can succeed once fresh measurements arrive.
      vision_detector_.restart_sequence();
      link_detector_.restart();
      // Only with fresh valid data: refused while a detector still fires.
      if (!faults_.request_clear()) return Reply::nack(Refusal::Faulted);
      state_.faults = 0;
      on_event(RunEvent::ClearFault);
      return Reply::ack();
  }
  return Reply::nack(Refusal::UnknownCommand, static_cast<std::uint16_t>(c));
}

Reply Controller::check_param(const ParamChange& c) const {
  const ParamInfo* p = settable_param(static_cast<std::uint8_t>(c.key));
  if (p == nullptr) return Reply::nack(Refusal::UnknownParam);
  if (busy() && (p->live == Live::WhileStopped || (p->live == Live::StatelessFixture && !fixture_.k_d_live()))) {
    return Reply::nack(Refusal::Busy);
  }
  return param_ok(*p, c.value) ? Reply::ack() : Reply::nack(Refusal::OutOfRange);
}

void Controller::apply_param(const ParamChange& c, FixtureConfig& target) {
  const Real v = c.value;
  ServoGains gains = servo_.config().gains;
  switch (c.key) {
    case ParamKey::C: target.admittance.c = v; break;
    case ParamKey::CTau: target.admittance.c_tau = v; break;
    case ParamKey::KD: target.k_d = v; break;
    case ParamKey::S1: target.scaling.s1 = v; break;
    case ParamKey::S2: target.scaling.s2 = v; break;
    case ParamKey::Kappa: target.scaling.kappa = v; break;
    case ParamKey::VMax: target.scaling.v_max = v; break;
    case ParamKey::ServoKp:
      gains.k_p.setConstant(v);
      (void)servo_.set_gains(gains);
      break;
    case ParamKey::ServoKv:
      gains.k_v.setConstant(v);
      (void)servo_.set_gains(gains);
      break;
    case ParamKey::TelemetryDecimation:
      config_.telemetry_decimation = static_cast<std::uint16_t>(v);
      break;
    case ParamKey::ForceCutoffHz:
      config_.sensing.force_cutoff_hz = v;
      (void)sensing_.set_cutoffs(v, config_.sensing.velocity_cutoff_hz);
      break;
    case ParamKey::VelocityCutoffHz:
      config_.sensing.velocity_cutoff_hz = v;
      (void)sensing_.set_cutoffs(config_.sensing.force_cutoff_hz, v);
      break;
    case ParamKey::VisionTimeoutS: config_.vision_timeout_s = v; break;
    case ParamKey::ParamRampS: config_.param_ramp_s = v; break;
    case ParamKey::VisionMode: config_.vision_mode = static_cast<VisionMode>(static_cast<std::uint8_t>(v)); break;
    case ParamKey::AccumulateSpacingM: config_.accumulate_spacing_m = v; break;
    case ParamKey::MaxFollowingErrorM:
      config_.servo.max_following_error_m = v;
      (void)servo_.set_max_following_error(v);
      break;
    default: break;  // not settable: check_param refused it
  }
  config_.servo.gains = servo_.config().gains;
}

Reply Controller::set_params(const ParamRequest& r) {
  // All or nothing: every change is checked before any is applied.
  const std::size_t n = r.count < kMaxParamChanges ? r.count : kMaxParamChanges;
  // bound: kMaxParamChanges
  for (std::size_t i = 0; i < n; ++i) {
    Reply answer = check_param(r.changes[i]);
    if (!answer.ok) {
      answer.detail = static_cast<std::uint16_t>(i);
      return answer;
    }
  }
  FixtureConfig target = fixture_.ramp_target();
  const Real k_d_before = target.k_d;
  // bound: kMaxParamChanges
  for (std::size_t i = 0; i < n; ++i) apply_param(r.changes[i], target);
  reference_.update(reference_config());
  const bool running = state_.run_state == RunState::Running;
  if (target.k_d != k_d_before && !running) {
    install_fixture(target);  // the robot does not move, so no state is lost
    return Reply::ack();
  }
  // Admittance, scaling and k_d: ramp from where they are now (bumpless),
  // over param_ramp_s of fixture ticks; at once when the robot does not move.
  const Real ticks = running ? config_.param_ramp_s / fixture_period_s_ : Real(0);
  fixture_.ramp_to(target, ticks < 1 ? 1 : static_cast<std::uint32_t>(ticks + Real(0.5)));
  if (!running) fixture_.advance_ramp();
  return Reply::ack();
}

Reply Controller::begin_task() {
  if (busy()) return Reply::nack(Refusal::Busy);
  task_ready_ = false;
  tracker_.reset();
  return Reply::ack();
}

Reply Controller::commit_task(const FixtureConfig& config) {
  if (busy()) return Reply::nack(Refusal::Busy);
  // Every vertex inside the workspace.
  const std::size_t n = path_.size() < path_.capacity() ? path_.size() : path_.capacity();
  // bound: Capacity of the PathBuffer (kDefaultPathCapacity in the firmware); the tick of a commit only
  for (std::size_t i = 0; i < n; ++i) {
    if (!vision_detector_.check_path_point(path_.vertex(i), faults_)) {
      return Reply::nack(Refusal::TaskInvalid, static_cast<std::uint16_t>(i));
    }
  }
  install_fixture(config);
  task_ready_ = true;
  return Reply::ack();
}

Reply Controller::measurement(const VisionSample& m, std::uint64_t now_us) {
  using safety::Admission;
  const Admission a = vision_detector_.admit(m, now_us, faults_);
  if (a == Admission::NotComputable) {
    return Reply::nack(Refusal::OutOfRange, static_cast<std::uint16_t>(MeasurementResult::NotFinite));
  }
  if (a != Admission::Admitted) return Reply::nack(Refusal::OutOfSequence, static_cast<std::uint16_t>(a));
  MeasurementResult r = MeasurementResult::Accepted;
  if (reference_.accept(m, now_us, vision_detector_, faults_, &r)) return Reply::ack();
  // Outside the workspace (r == Accepted): OutOfRange without a detail.
  return Reply::nack(Refusal::OutOfRange, static_cast<std::uint16_t>(r));
}

Reply Controller::camera(const CameraCalibration& c) {
  if (state_.run_state == RunState::Running) return Reply::nack(Refusal::Busy);
  const ConfigError e = reference_.input().set_calibration(c);
  return e.ok() ? Reply::ack() : Reply::nack(Refusal::OutOfRange, static_cast<std::uint16_t>(e.index < 0 ? 0 : e.index));
}

void Controller::check_link(std::uint32_t bad_frames, std::uint32_t frames_ok, std::uint64_t now_us) {
  link_detector_.check(bad_frames, frames_ok, now_us, driving_, faults_);
}

}  // namespace vf::runtime
