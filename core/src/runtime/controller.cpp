#include "vf/runtime/controller.hpp"

#include <cmath>

namespace vf::runtime {
namespace {

using protocol::NackReason;
using protocol::ParamId;

}  // namespace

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
  };
  e = check_rows(scalars);
  if (!e.ok()) return e;
  return safety::check(c.safety);
}

Controller::Controller(Path& path, ClosestPointTracker& tracker)
    : path_(path), tracker_(tracker), reference_(path), fixture_(path, tracker), loader_(path) {
  (void)configure(ControllerConfig());
}

ConfigError Controller::configure(const ControllerConfig& config, bool watchdog_reset) {
  if (state_.run_state == RunState::Running || state_.run_state == RunState::Taring) {
    return ConfigError::at("controller", "cannot be reconfigured while running");
  }
  const ConfigError e = check(config);
  if (!e.ok()) return e;
  config_ = config;
  period_s_ = 1 / config.rate_hz;
  fixture_period_s_ = runtime::fixture_period_s(config);
  (void)sensing_.configure(config.sensing, period_s_);
  (void)servo_.configure(config.servo, period_s_);
  (void)supervisor_.configure(config.safety, period_s_, fixture_period_s_);
  install_fixture(config.fixture);
  reference_.configure({config.vision_mode, config.vision_timeout_s, config.vision_prediction,
                        config.accumulate_spacing_m});
  fixture_phase_ = 0;
  task_ready_ = true;
  if (watchdog_reset) latch(kFaultWatchdogReset);
  return e;
}

void Controller::install_fixture(const FixtureConfig& config) { fixture_.install(config, fixture_period_s_); }

void Controller::on_event(RunEvent e) { state_.run_state = next_state(state_.run_state, e, after_tare_); }

void Controller::on_faults() {
  if (supervisor_.latched() != 0) on_event(RunEvent::FaultLatched);
}

void Controller::latch(std::uint32_t bits) {
  for (std::size_t i = 0; i < safety::kFaultCount; ++i) {
    if ((bits & (1U << i)) != 0) supervisor_.latch(static_cast<safety::Fault>(i));
  }
  state_.faults = supervisor_.latched();
}

void Controller::tick(hal::Encoders& encoders, hal::ForceAdc& force, hal::MotorPwm& motors,
                      std::uint64_t now_us) {
  StateRecord& s = state_;
  ++s.tick;
  s.time_us = now_us;
  // The safety supervisor watches every stage from here on; the
  // motors are "driving" when they were enabled after the last tick.
  supervisor_.begin_tick(s.tick, now_us, s.motors_enabled);

  // 1. Sense: each device is read once; the device and motion detectors
  // check what was read and what it became.
  std::uint32_t counts[kAxisCount] = {0, 0, 0};
  std::int32_t codes[kMaxForceChannels] = {};
  const std::uint8_t encoder_status = encoders.read(counts);
  const std::uint8_t force_status = force.read(codes);
  const SensedState& sensed =
      sensing_.update(counts, encoders.counter_bits(), encoder_status, codes, force_status);
  s.sensed = sensed;
  supervisor_.check_devices(encoder_status, codes, config_.sensing.force_channels, force_status, s.motors_enabled);
  supervisor_.check_sensed(sensed);

  // 2. Reference: vision's age and staleness every tick, the reference
  // itself at fixture ticks (below).
  s.reference = reference_.observe(now_us, sensed, supervisor_);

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

  // 3. Fixture and 4. command gate, at fixture ticks and only while
  // running: the fixture has state (fine positioning, task progress) that
  // must follow the commands actually executed.
  if (fixture_tick) s.fixture = FixtureOutput();
  if (s.fixture_ran) {
    const FixtureInput in{sensed.x_m, sensed.f_n};
    s.fixture = fixture_.run(in, reference_.at(sensed.x_m, sensed.v_mps));
    // Stale (or no) vision: the vision safe mode, stop or isotropic-slow.
    if (stale) s.fixture.v = supervisor_.safe_command(supervisor_.vision_reaction(), sensed.f_n, c, v_max);
    // Non-finite, velocity and acceleration limits, the workspace wall.
    s.fixture.v = supervisor_.filter_command(s.fixture.v, sensed.x_m, sensed.f_n);
    on_faults();
  } else if (running) {
    // Between fixture ticks the servo tracks the last command; stale vision
    // and the workspace wall act at once.
    if (stale) s.fixture.v = supervisor_.safe_command(supervisor_.vision_reaction(), sensed.f_n, c, v_max);
    s.fixture.v = supervisor_.workspace_wall(s.fixture.v, sensed.x_m, sensed.f_n);
  }

  // 6. Actuation gate (before the servo: it decides whether the servo
  // drives). A latched fault holds (zero velocity, or isotropic slow) with
  // the servo if the motors are on, or disables them.
  const safety::Reaction reaction = supervisor_.reaction();
  const bool holding = s.run_state == RunState::Fault && reaction != safety::Reaction::Disable &&
                       (running || s.motors_enabled);
  if (holding) s.fixture.v = supervisor_.safe_command(reaction, sensed.f_n, c, v_max);
  Vec3 duty = Vec3::Zero();
  bool drive = s.run_state == RunState::Running || holding;
  // 5. Servo (eq. (16)), then the gate's last word on its output.
  if (drive) {
    s.servo = servo_.step(s.fixture.v, sensed.x_m, sensed.v_mps);
    supervisor_.check_servo(s.servo, sensed.x_m);
    on_faults();
    drive = supervisor_.reaction() != safety::Reaction::Disable;
    if (drive) duty = s.servo.duty;
  }
  if (!drive) {
    servo_.reset(sensed.x_m);  // enabling later starts without a bump
    s.servo = servo_.last();
  }
  if (s.run_state == RunState::Taring && !sensing_.taring()) {
    if (after_tare_ == RunState::Running && supervisor_.latched() == 0) fixture_.reset();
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
  s.reaction = supervisor_.reaction();
  supervisor_.end_tick();
  s.faults = supervisor_.latched();
  s.new_faults = supervisor_.take_new_faults();
}

Reply Controller::command(std::uint8_t code) {
  const RunState rs = state_.run_state;
  switch (static_cast<protocol::CommandCode>(code)) {
    case protocol::CommandCode::Start:
      if (rs == RunState::Fault || supervisor_.latched() != 0) return Reply::nack(NackReason::Faulted);
      if (rs == RunState::Running || rs == RunState::Taring) return Reply::ack();
      if (!task_ready_ || loader_.loading()) return Reply::nack(NackReason::NoTask);
      sensing_.start_tare();  // tare at start: the hand is off the handle
      after_tare_ = RunState::Running;
      on_event(RunEvent::Start);
      return Reply::ack();
    case protocol::CommandCode::Stop:
      on_event(RunEvent::Stop);
      // A fault that holds the position keeps the motors on only while they
      // were on: Stop ends the hold at the next tick (motors off, brake on),
      // even while the fault cannot be cleared.
      state_.motors_enabled = false;
      return Reply::ack();
    case protocol::CommandCode::Tare:
      if (rs == RunState::Fault) return Reply::nack(NackReason::Faulted);
      if (rs != RunState::Taring) after_tare_ = rs;
      sensing_.start_tare();
      on_event(RunEvent::Tare);
      return Reply::ack();
    case protocol::CommandCode::ClearFault:
      // Only with fresh valid data: refused while a detector still fires.
      if (!supervisor_.request_clear()) return Reply::nack(NackReason::Faulted);
      state_.faults = 0;
      on_event(RunEvent::ClearFault);
      return Reply::ack();
  }
  return Reply::nack(NackReason::UnknownCommand, code);
}

Reply Controller::check_param(const protocol::ParamEntry& e) const {
  const ParamInfo* p = settable_param(e.param);
  if (p == nullptr) return Reply::nack(NackReason::UnknownParam);
  const bool running = state_.run_state == RunState::Running || state_.run_state == RunState::Taring;
  if (running && (p->live == Live::WhileStopped || (p->live == Live::StatelessFixture && !fixture_.k_d_live()))) {
    return Reply::nack(NackReason::Busy);
  }
  // kappa and v_max: a negative value on the wire stands for infinity.
  const Real v = p->type == ParamType::RealOrInfinity ? protocol::limit_from_wire(e.value) : e.value;
  return param_ok(*p, v) ? Reply::ack() : Reply::nack(NackReason::OutOfRange);
}

void Controller::apply_param(const protocol::ParamEntry& e, FixtureConfig& target) {
  const Real v = e.value;
  ServoGains gains = servo_.config().gains;
  switch (static_cast<ParamId>(e.param)) {
    case ParamId::AdmittanceC: target.admittance.c = v; break;
    case ParamId::CTau: target.admittance.c_tau = v; break;
    case ParamId::KD: target.k_d = v; break;
    case ParamId::ScalingS1: target.scaling.s1 = v; break;
    case ParamId::ScalingS2: target.scaling.s2 = v; break;
    case ParamId::ScalingKappa: target.scaling.kappa = protocol::limit_from_wire(v); break;
    case ParamId::VMax: target.scaling.v_max = protocol::limit_from_wire(v); break;
    case ParamId::ServoKp:
      gains.k_p.setConstant(v);
      (void)servo_.set_gains(gains);
      break;
    case ParamId::ServoKv:
      gains.k_v.setConstant(v);
      (void)servo_.set_gains(gains);
      break;
    case ParamId::TelemetryDecimation:
      config_.telemetry_decimation = static_cast<std::uint16_t>(v);
      break;
    case ParamId::ForceCutoffHz:
      config_.sensing.force_cutoff_hz = v;
      (void)sensing_.set_cutoffs(v, config_.sensing.velocity_cutoff_hz);
      break;
    case ParamId::VelocityCutoffHz:
      config_.sensing.velocity_cutoff_hz = v;
      (void)sensing_.set_cutoffs(config_.sensing.force_cutoff_hz, v);
      break;
    case ParamId::VisionTimeoutS: config_.vision_timeout_s = v; break;
    case ParamId::ParamRampS: config_.param_ramp_s = v; break;
    case ParamId::VisionMode: config_.vision_mode = static_cast<VisionMode>(static_cast<std::uint8_t>(v)); break;
    case ParamId::AccumulateSpacingM: config_.accumulate_spacing_m = v; break;
    case ParamId::MaxFollowingErrorM:
      config_.servo.max_following_error_m = v;
      (void)servo_.set_max_following_error(v);
      break;
  }
  config_.servo.gains = servo_.config().gains;
}

Reply Controller::set_params(const protocol::ParamSet& m) {
  // All or nothing: every entry is checked before any is applied. A value
  // that is not finite (or too large to compute with) also latches a fault.
  const bool computable = supervisor_.check_request(m);
  for (std::size_t i = 0; i < m.count; ++i) {
    Reply r = check_param(m.entries[i]);
    if (!r.ok) {
      r.detail = static_cast<std::uint16_t>(i);
      return r;
    }
  }
  if (!computable) return Reply::nack(NackReason::OutOfRange);
  FixtureConfig target = fixture_.ramp_target();
  const Real k_d_before = target.k_d;
  for (std::size_t i = 0; i < m.count; ++i) apply_param(m.entries[i], target);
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

Reply Controller::task(const protocol::TaskUpload& m) {
  if (state_.run_state == RunState::Running || state_.run_state == RunState::Taring) {
    return Reply::nack(NackReason::Busy);
  }
  // A value too large to compute with (or not finite) latches a fault. The
  // loader still reads the part, so that the Nack names the field; a part
  // the loader would take is refused all the same, and the upload abandoned.
  ParamKey bad_key = ParamKey::Segment;
  const bool computable = supervisor_.check_request(m, &bad_key);
  const bool begin = m.part == static_cast<std::uint8_t>(protocol::TaskPart::Begin);
  const bool commit = m.part == static_cast<std::uint8_t>(protocol::TaskPart::Commit);
  Reply r = loader_.handle(m, period_s_);
  if (begin) {
    task_ready_ = false;
    tracker_.reset();
  }
  if (!computable && r.ok) {
    loader_.abandon();
    const bool vertices = m.part == static_cast<std::uint8_t>(protocol::TaskPart::Vertices);
    const int segment = m.part == static_cast<std::uint8_t>(protocol::TaskPart::Segment) ? m.segment.index : -1;
    r = vertices ? Reply::nack(NackReason::TaskInvalid, m.first_vertex)
                 : Reply::nack(NackReason::FieldInvalid, field_detail(segment, bad_key));
  }
  if (!computable) return r;
  if (commit && r.ok) {
    const int bad_vertex = supervisor_.check_path(path_);  // inside the workspace
    if (bad_vertex >= 0) return Reply::nack(NackReason::TaskInvalid, static_cast<std::uint16_t>(bad_vertex));
    install_fixture(loader_.committed());
    task_ready_ = true;
  }
  return r;
}

Reply Controller::measurement(const protocol::TrackerMeasurement& m, std::uint64_t now_us) {
  using Admission = safety::Supervisor::Admission;
  const Admission a = supervisor_.admit_measurement(m, now_us);
  if (a == Admission::NotComputable) {
    return Reply::nack(NackReason::OutOfRange, static_cast<std::uint16_t>(MeasurementResult::NotFinite));
  }
  if (a != Admission::Admitted) return Reply::nack(NackReason::OutOfSequence, static_cast<std::uint16_t>(a));
  MeasurementResult r = MeasurementResult::Accepted;
  if (reference_.accept(m, now_us, supervisor_, &r)) return Reply::ack();
  // Outside the workspace (r == Accepted): OutOfRange without a detail.
  return Reply::nack(NackReason::OutOfRange, static_cast<std::uint16_t>(r));
}

Reply Controller::camera(const protocol::CameraCalibration& m) {
  if (state_.run_state == RunState::Running) return Reply::nack(NackReason::Busy);
  if (!supervisor_.check_request(m)) return Reply::nack(NackReason::OutOfRange);
  const ConfigError e = reference_.input().set_calibration(from_message(m));
  return e.ok() ? Reply::ack() : Reply::nack(NackReason::OutOfRange, static_cast<std::uint16_t>(e.index < 0 ? 0 : e.index));
}

}  // namespace vf::runtime
