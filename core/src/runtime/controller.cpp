#include "vf/runtime/controller.hpp"

#include <cmath>

namespace vf::runtime {
namespace {

using protocol::NackReason;
using protocol::ParamId;

// Linear interpolation that does not produce NaN from an infinite end: a
// ramp to or from infinity jumps to the new value.
Real ramp_value(Real from, Real to, Real w) {
  if (!is_finite(from) || !is_finite(to)) return to;
  return from + (to - from) * w;
}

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

ConfigError check(const ControllerConfig& c) {
  if (!param_ok(ParamKey::RateHz, c.rate_hz)) return table_error(ParamKey::RateHz);
  ConfigError e = check(c.sensing);
  if (!e.ok()) return e;
  e = check(c.servo);
  if (!e.ok()) return e;
  FixtureConfig fixture = c.fixture;
  fixture.control_period_s = 1 / c.rate_hz;
  const ConfigProblem p = check_fixture_config(fixture);
  if (!p.ok()) return ConfigError::at(p.key, p.problem, p.segment);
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

Controller::Controller(Path& path, ClosestPointTracker& tracker)
    : path_(path), tracker_(tracker), loader_(path), fixture_(FixtureConfig(), &path, &tracker) {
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
  (void)sensing_.configure(config.sensing, period_s_);
  (void)servo_.configure(config.servo, period_s_);
  (void)supervisor_.configure(config.safety, period_s_);
  install_fixture(config.fixture);
  history_.clear();
  curvature_ = CurvatureEstimator(config.vision_prediction.curvature_min_baseline_m, config.vision_prediction.max_curvature_per_m,
                                  config.vision_prediction.curvature_smoothing);
  local_path_valid_ = false;
  progress_ = ProgressMonitor(config.progress);
  task_ready_ = true;
  if (watchdog_reset) latch(kFaultWatchdogReset);
  return e;
}

void Controller::install_fixture(const FixtureConfig& config) {
  FixtureConfig c = config;
  c.control_period_s = period_s_;
  fixture_ = VirtualFixture(c, &path_, &tracker_);
  tracker_.reset();
  ramp_to_a_ = ramp_from_a_ = c.admittance;
  ramp_to_s_ = ramp_from_s_ = c.scaling;
  ramp_to_k_d_ = ramp_from_k_d_ = c.k_d;
  ramp_ticks_ = ramp_done_ = 0;
}

void Controller::latch(std::uint32_t bits) {
  for (std::size_t i = 0; i < safety::kFaultCount; ++i) {
    if ((bits & (1U << i)) != 0) supervisor_.latch(static_cast<safety::Fault>(i));
  }
  state_.faults = supervisor_.latched();
}

void Controller::advance_ramp() {
  if (ramp_done_ >= ramp_ticks_) return;
  ++ramp_done_;
  const Real w = static_cast<Real>(ramp_done_) / static_cast<Real>(ramp_ticks_);
  Admittance a;
  a.c = ramp_value(ramp_from_a_.c, ramp_to_a_.c, w);
  a.c_tau = ramp_value(ramp_from_a_.c_tau, ramp_to_a_.c_tau, w);
  Scaling s;
  s.s1 = ramp_value(ramp_from_s_.s1, ramp_to_s_.s1, w);
  s.s2 = ramp_value(ramp_from_s_.s2, ramp_to_s_.s2, w);
  s.kappa = ramp_value(ramp_from_s_.kappa, ramp_to_s_.kappa, w);
  s.v_max = ramp_value(ramp_from_s_.v_max, ramp_to_s_.v_max, w);
  const Real k_d = ramp_value(ramp_from_k_d_, ramp_to_k_d_, w);
  if (k_d != fixture_.config().k_d) {
    // VirtualFixture has no k_d setter: rebuild it, keeping the tracker
    // (k_d_live() said the fixture holds no other state).
    FixtureConfig c = fixture_.config();
    c.k_d = k_d;
    c.admittance = a;
    c.scaling = s;
    fixture_ = VirtualFixture(c, &path_, &tracker_);
    return;
  }
  fixture_.set_admittance(a);
  fixture_.set_scaling(s);
}

FixtureOutput Controller::paper_step(const FixtureInput& in, const Vec3& v_mps) {
  FixtureOutput out;
  out.mode = Mode::Degenerate;
  if (state_.vision_stale) return out;  // hold still: no current reference
  const FixtureConfig& c = fixture_.config();
  const VisionPrediction& vp = config_.vision_prediction;
  ClosestPoint cp;
  cp.point = state_.vision.point_m;
  cp.tangent = state_.vision.tangent;
  if ((vp.latency_compensation || vp.curvature_feed_forward) && local_path_valid_) {
    const Real max_shift_m = vp.latency_compensation ? vp.max_shift_m : Real(0);
    const Real lead_m = vp.curvature_feed_forward ? std::sqrt(v_mps.squaredNorm()) * vp.lead_time_s : Real(0);
    const PredictedReference r = predict_reference(local_path_, in.x_a, max_shift_m, lead_m);
    cp.point = r.point;
    cp.tangent = r.tangent;
  }
  cp.distance_m = (cp.point - in.x_a).norm();
  cp.valid = true;
  const Guidance g = curve_guidance(cp, in.x_a, in.f, c.k_d, c.admittance.c_tau);  // eqs. (12)-(13)
  out = apply_admittance(g, c.admittance, c.scaling, in.f);
  const Real k = std::sqrt(curvature_.curvature().squaredNorm());  // slowing for the measured curvature
  out.v = cap_speed(out.v, curvature_speed_limit(k, c.curvature_speed.lateral_accel_mps2), &out.clamped);
  return out;
}

void Controller::take_measurement_for_prediction() {
  // A new measurement becomes the local path: its point where the path was
  // at capture, its tangent, and the curvature from successive measurements.
  const VisionMeasurement& m = vision_.latest();
  Vec3 point = m.point_m;
  if (config_.vision_prediction.latency_compensation && m.valid) {
    Vec3 x_capture;
    Vec3 x_receipt;
    if (history_.at(m.capture_time_us, &x_capture) && history_.at(m.received_us, &x_receipt)) {
      // The tracker added the position it knew at receipt to an offset it
      // measured at capture: put the offset back on the tool at capture.
      if (config_.vision_prediction.point_uses_position_at_receipt) point += x_capture - x_receipt;
    }
  }
  curvature_.update(point, m.tangent);
  local_path_.point = point;
  local_path_.tangent = m.tangent;
  local_path_.curvature = curvature_.curvature();
  local_path_valid_ = m.valid;
}

void Controller::tick(hal::Encoders& encoders, hal::ForceAdc& force, hal::MotorPwm& motors,
                      std::uint64_t now_us) {
  StateRecord& s = state_;
  ++s.tick;
  s.time_us = now_us;
  // The safety supervisor watches every stage from here on; the
  // motors are "driving" when they were enabled after the last tick.
  supervisor_.begin_tick(s.tick, now_us, s.motors_enabled);

  // Sense.
  std::uint32_t counts[kAxisCount] = {0, 0, 0};
  std::int32_t codes[kMaxForceChannels] = {};
  const std::uint8_t encoder_status = encoders.read(counts);
  const std::uint8_t force_status = force.read(codes);
  const SensedState& sensed =
      sensing_.update(counts, encoders.counter_bits(), encoder_status, codes, force_status);
  s.sensed = sensed;
  supervisor_.check_devices(encoder_status, codes, config_.sensing.force_channels, force_status, s.motors_enabled);
  supervisor_.check_sensed(sensed);
  if (config_.vision_mode == VisionMode::Paper) history_.push(now_us, sensed.x_m);

  // Vision.
  s.vision = vision_.latest();
  s.vision_age_s = vision_.age_s(now_us);
  const bool vision_used = config_.vision_mode != VisionMode::Off;
  s.vision_stale = vision_used ? supervisor_.check_vision(s.vision.valid, s.vision.received_us, now_us,
                                                          config_.vision_timeout_s)
                               : !s.vision.valid || s.vision_age_s > config_.vision_timeout_s;
  if (config_.vision_mode == VisionMode::Accumulate && vision_.take_new()) {
    const Vec3& p = s.vision.point_m;
    const std::size_t n = path_.size();
    if (n == 0 || (p - path_.vertex(n - 1)).norm() >= config_.accumulate_spacing_m) {
      if (path_.append(p) == PathAppend::Full) ++s.path_full_drops;
    }
  }
  s.path_vertices = static_cast<std::uint32_t>(path_.size());

  // Fixture and scaling (eqs. (6), (31)-(32)), only while running: the
  // fixture has state (fine positioning, task progress) that must follow the
  // commands actually executed.
  advance_ramp();
  if (supervisor_.latched() != 0) s.run_state = RunState::Fault;
  const bool running = s.run_state == RunState::Running;
  const Real c = fixture_.config().admittance.c;
  const Real v_max = fixture_.config().scaling.v_max;
  s.fixture = FixtureOutput();
  if (running) {
    const FixtureInput in{sensed.x_m, sensed.f_n};
    s.fixture = config_.vision_mode == VisionMode::Paper ? paper_step(in, sensed.v_mps) : fixture_.step(in);
    // Stale (or no) vision: the fixture's safe mode, stop or isotropic-slow.
    if (vision_used && s.vision_stale) {
      s.fixture.v = supervisor_.safe_command(supervisor_.vision_reaction(), sensed.f_n, c, v_max);
    }
    // Non-finite, velocity and acceleration limits, the workspace wall.
    s.fixture.v = supervisor_.filter_command(s.fixture.v, sensed.x_m, sensed.f_n);
    if (supervisor_.latched() != 0) s.run_state = RunState::Fault;
  }
  if (!running) progress_.reset();
  s.stalled = running && progress_.update(progress_.measure(fixture_.config(), s.fixture, sensed.x_m, sensed.v_mps,
                                                            config_.vision_mode != VisionMode::Paper, period_s_),
                                          period_s_, s.fixture.reached);
  // A latched fault: hold (zero velocity, or isotropic slow) with the servo
  // if the motors are on, or disable them.
  const safety::Reaction reaction = supervisor_.reaction();
  const bool holding = s.run_state == RunState::Fault && reaction != safety::Reaction::Disable &&
                       (running || s.motors_enabled);
  if (holding) s.fixture.v = supervisor_.safe_command(reaction, sensed.f_n, c, v_max);
  Vec3 duty = Vec3::Zero();
  bool drive = s.run_state == RunState::Running || holding;
  if (drive) {
    s.servo = servo_.step(s.fixture.v, sensed.x_m, sensed.v_mps);  // eq. (16)
    supervisor_.check_servo(s.servo, sensed.x_m);
    if (supervisor_.latched() != 0) s.run_state = RunState::Fault;
    drive = supervisor_.reaction() != safety::Reaction::Disable;
    if (drive) duty = s.servo.duty;
  }
  if (!drive) {
    servo_.reset(sensed.x_m);  // enabling later starts without a bump
    s.servo = servo_.last();
  }
  if (s.run_state == RunState::Taring && !sensing_.taring()) {
    if (after_tare_ == RunState::Running && supervisor_.latched() == 0) fixture_.reset();
    s.run_state = after_tare_;
  }

  // PWM: the duty first, then enable (or the other way round when stopping).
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
  RunState& rs = state_.run_state;
  switch (static_cast<protocol::CommandCode>(code)) {
    case protocol::CommandCode::Start:
      if (rs == RunState::Fault || supervisor_.latched() != 0) return Reply::nack(NackReason::Faulted);
      if (rs == RunState::Running || rs == RunState::Taring) return Reply::ack();
      if (!task_ready_ || loader_.loading()) return Reply::nack(NackReason::NoTask);
      sensing_.start_tare();  // tare at start: the hand is off the handle
      after_tare_ = RunState::Running;
      rs = RunState::Taring;
      return Reply::ack();
    case protocol::CommandCode::Stop:
      if (rs != RunState::Fault) rs = RunState::Idle;
      // A fault that holds the position keeps the motors on only while they
      // were on: Stop ends the hold at the next tick (motors off, brake on),
      // even while the fault cannot be cleared.
      state_.motors_enabled = false;
      return Reply::ack();
    case protocol::CommandCode::Tare:
      if (rs == RunState::Fault) return Reply::nack(NackReason::Faulted);
      if (rs != RunState::Taring) after_tare_ = rs;
      sensing_.start_tare();
      rs = RunState::Taring;
      return Reply::ack();
    case protocol::CommandCode::ClearFault:
      // Only with fresh valid data: refused while a detector still fires.
      if (!supervisor_.request_clear()) return Reply::nack(NackReason::Faulted);
      state_.faults = 0;
      if (rs == RunState::Fault) rs = RunState::Idle;
      return Reply::ack();
  }
  return Reply::nack(NackReason::UnknownCommand, code);
}

Reply Controller::check_param(const protocol::ParamEntry& e) const {
  const ParamInfo* p = settable_param(e.param);
  if (p == nullptr) return Reply::nack(NackReason::UnknownParam);
  const bool running = state_.run_state == RunState::Running || state_.run_state == RunState::Taring;
  if (running && (p->live == Live::WhileStopped || (p->live == Live::StatelessFixture && !k_d_live()))) {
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
  FixtureConfig target = fixture_.config();
  target.admittance = ramp_to_a_;
  target.scaling = ramp_to_s_;
  const Real k_d_before = target.k_d;
  for (std::size_t i = 0; i < m.count; ++i) apply_param(m.entries[i], target);
  const bool running = state_.run_state == RunState::Running;
  if (target.k_d != k_d_before && !running) {
    install_fixture(target);  // the robot does not move, so no state is lost
    return Reply::ack();
  }
  // Admittance, scaling and k_d: ramp from where they are now (bumpless); at
  // once when the robot does not move.
  ramp_from_a_ = fixture_.config().admittance;
  ramp_from_s_ = fixture_.config().scaling;
  ramp_from_k_d_ = fixture_.config().k_d;
  ramp_to_a_ = target.admittance;
  ramp_to_s_ = target.scaling;
  ramp_to_k_d_ = target.k_d;
  const Real ticks = running ? config_.param_ramp_s / period_s_ : Real(0);
  ramp_ticks_ = ticks < 1 ? 1 : static_cast<std::uint32_t>(ticks + Real(0.5));
  ramp_done_ = 0;
  if (!running) advance_ramp();
  return Reply::ack();
}

bool Controller::k_d_live() const {
  const FixtureConfig& c = fixture_.config();
  const bool stateless_kind =
      c.kind == FixtureKind::Curve || c.kind == FixtureKind::Tube || c.kind == FixtureKind::Plane;
  // Paper mode reads k_d from the configuration and never steps the fixture.
  return config_.vision_mode == VisionMode::Paper || (stateless_kind && !positioning_enabled(c.positioning));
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
  const MeasurementResult r = vision_.accept(m, now_us);
  if (r == MeasurementResult::Accepted) {
    if (supervisor_.check_path_point(vision_.latest().point_m)) {
      if (config_.vision_mode == VisionMode::Paper) take_measurement_for_prediction();
      return Reply::ack();
    }
    vision_.clear();  // outside the workspace: never used
    local_path_valid_ = false;
    return Reply::nack(NackReason::OutOfRange);
  }
  return Reply::nack(NackReason::OutOfRange, static_cast<std::uint16_t>(r));
}

Reply Controller::camera(const protocol::CameraCalibration& m) {
  if (state_.run_state == RunState::Running) return Reply::nack(NackReason::Busy);
  if (!supervisor_.check_request(m)) return Reply::nack(NackReason::OutOfRange);
  const ConfigError e = vision_.set_calibration(from_message(m));
  return e.ok() ? Reply::ack() : Reply::nack(NackReason::OutOfRange, static_cast<std::uint16_t>(e.index < 0 ? 0 : e.index));
}

}  // namespace vf::runtime
