// The supervisor inside the whole loop (Runtime with fakes): it really gates
// the PWM. A non-finite sweep over every float input channel, vision
// staleness at 30 and 60 Hz, latched faults that stay latched, and the
// reactions (hold: motors on, v = 0; disable: motors off, brake, duty 0).
#include "vf/link/runtime.hpp"

#include "support/runtime_rig.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>
#include <memory>

using namespace vf::protocol;
using vf::Real;
using vf::Vec3;
using vf::runtime::RunState;
using vf::safety::Fault;
using vf::safety::fault_bit;
using vf_test::RuntimeRig;

namespace {

constexpr std::int32_t kBias = 200;  // codes on every force channel at rest

vf::runtime::ControllerConfig safety_loop_config(vf::runtime::VisionMode mode) {
  vf::runtime::ControllerConfig c;
  c.sensing.tare_samples = 5;
  c.telemetry_decimation = 1;
  c.vision_mode = mode;
  if (mode == vf::runtime::VisionMode::Paper) c.fixture.kind = vf::FixtureKind::Curve;  // the measured curve
  c.fixture.admittance = {0.005F, 0.0F};  // hard: motion only along the path
  c.fixture.k_d = 300;
  return c;
}

void push_force(RuntimeRig& rig, float fx_n, float fy_n) {
  rig.force.set_code(0, kBias + static_cast<std::int32_t>(std::lround(fx_n * 1000)));
  rig.force.set_code(1, kBias + static_cast<std::int32_t>(std::lround(fy_n * 1000)));
}

// The path is the x axis; the tracker sees its point next to the tool (at
// x_m; the tool starts at (0.05, 0.0005, 0)).
TrackerMeasurement on_x_axis(std::uint32_t sequence, std::uint64_t capture_us, float x_m = 0.05F) {
  TrackerMeasurement m;
  m.sequence = sequence;
  m.capture_time_us = capture_us;
  m.point[0] = x_m;
  m.tangent[0] = 1;
  return m;
}

// Configured, started, tared and running, with the tool at (50, 0.5, 0) mm;
// in paper mode with one fresh measurement.
std::unique_ptr<RuntimeRig> running(vf::runtime::VisionMode mode = vf::runtime::VisionMode::Paper,
                                    vf::safety::SafetyConfig safety = {}) {
  auto rig = std::make_unique<RuntimeRig>();
  vf::runtime::ControllerConfig c = safety_loop_config(mode);
  c.safety = safety;
  const vf::ConfigError e = rig->runtime.configure(c);
  CHECK_TRUE_TEXT(e.ok(), e.field);
  rig->set_position_counts(50000, 500, 0);
  for (std::size_t ch = 0; ch < 6; ++ch) rig->force.set_code(ch, kBias);
  Command start;
  start.command = static_cast<std::uint8_t>(CommandCode::Start);
  rig->send(start);
  rig->tick(6);
  CHECK_TRUE(rig->runtime.controller().state().run_state == RunState::Running);
  if (mode == vf::runtime::VisionMode::Paper) rig->send(on_x_axis(1, rig->clock.now_us()));
  push_force(*rig, 1.0F, 0.3F);
  rig->tick(2);
  CHECK_TRUE(rig->motors.enabled());
  CHECK_FALSE(rig->runtime.controller().state().v_command_mps.isZero());
  (void)rig->received();
  return rig;
}

bool telemetry_finite(const Telemetry& t) {
  const float* groups[] = {t.x_m, t.v_mps, t.f_n, t.v_cmd_mps, t.error_m, t.x_d_m, t.duty};
  for (const float* g : groups) {
    for (int i = 0; i < 3; ++i) {
      if (!vf::is_finite(g[i])) return false;
    }
  }
  return vf::is_finite(t.k_f) && vf::is_finite(t.c_tau_eff) && vf::is_finite(t.s_hat_m) && vf::is_finite(t.vision_age_s);
}

// Outputs finite, the PWM at 0 with the motors off and the brake on, the
// fault latched and reported, telemetry finite.
void check_disabled_by(RuntimeRig& rig, Fault fault, const char* what) {
  const auto& s = rig.runtime.controller().state();
  CHECK_TEXT((s.faults & fault_bit(fault)) != 0, what);
  CHECK_TEXT(s.reaction == vf::safety::Reaction::Disable, what);
  CHECK_FALSE_TEXT(rig.motors.enabled(), what);
  CHECK_TEXT(rig.motors.brake(), what);
  for (std::size_t i = 0; i < 3; ++i) CHECK_EQUAL_TEXT(0.0F, rig.motors.duty(i), what);
  CHECK_TEXT(vf::is_finite(s.v_command_mps) && vf::is_finite(s.servo.duty) && vf::is_finite(s.duty), what);
  bool reported = false;
  bool telemetry_ok = true;
  std::size_t telemetry = 0;
  for (const auto& f : rig.received()) {
    FaultReport fr;
    Telemetry t;
    if (vf_test::payload_as(f, fr) && fr.code == vf::safety::fault_index(fault)) reported = true;
    if (vf_test::payload_as(f, t)) {
      ++telemetry;
      telemetry_ok = telemetry_ok && telemetry_finite(t) && (t.faults & fault_bit(fault)) != 0;
    }
  }
  CHECK_TEXT(reported, what);
  CHECK_TEXT(telemetry > 0 && telemetry_ok, what);
}

const Real kNonFinite[] = {std::numeric_limits<Real>::quiet_NaN(), std::numeric_limits<Real>::signaling_NaN(),
                           std::numeric_limits<Real>::infinity(), -std::numeric_limits<Real>::infinity(),
                           std::numeric_limits<Real>::max(), -std::numeric_limits<Real>::max()};
const Real kDenormal[] = {std::numeric_limits<Real>::denorm_min(), -std::numeric_limits<Real>::denorm_min(),
                          std::numeric_limits<Real>::min() / 4};

// Channel k of a tracker measurement: point 0-2, tangent 3-5, half-width 6.
TrackerMeasurement measurement_with(int k, Real value, std::uint32_t sequence, std::uint64_t now_us) {
  TrackerMeasurement m = on_x_axis(sequence, now_us);
  float* fields[7] = {&m.point[0], &m.point[1], &m.point[2], &m.tangent[0], &m.tangent[1], &m.tangent[2], &m.half_width};
  if (k == 6) m.flags = kHasHalfWidth;
  *fields[k] = value;
  return m;
}

ParamSet param_with(std::uint8_t id, Real value) {
  ParamSet p;
  p.count = 1;
  p.entries[0] = {id, value};
  return p;
}

}  // namespace

TEST_GROUP(SafetyLoop){};

TEST(SafetyLoop, testThatANonFiniteSweepOverRunningInputsLatchesAndZeroesThePwm) {
  int cases = 0;
  for (const Real value : kNonFinite) {
    for (int k = 0; k < 7; ++k) {
      auto rig = running();
      rig->send(measurement_with(k, value, 2, rig->clock.now_us()));
      rig->tick();  // received (and the telemetry of that tick sent)
      (void)rig->received();
      rig->tick();  // handed to the controller
      check_disabled_by(*rig, Fault::NonFinite, "measurement");
      ++cases;
    }
    for (std::uint8_t id = 1; id <= 17; ++id) {
      auto rig = running();
      rig->send(param_with(id, value));
      rig->tick();
      check_disabled_by(*rig, Fault::NonFinite, param_name(id));
      ++cases;
    }
  }
  CHECK_EQUAL(6 * 24, cases);
}

TEST(SafetyLoop, testThatANonFiniteSweepOverIdleInputsLatchesAndStartIsRefused) {
  for (const Real value : kNonFinite) {
    // Camera calibration (13 floats) and task upload floats, while idle.
    for (int k = 0; k < 13; ++k) {
      RuntimeRig rig;
      CHECK_TRUE(rig.runtime.configure(safety_loop_config(vf::runtime::VisionMode::Paper)).ok());
      CameraCalibration cal;
      cal.metres_per_pixel = 1e-4F;
      if (k == 0) cal.metres_per_pixel = value;
      if (k >= 1 && k <= 9) cal.rotation[k - 1] = value;
      if (k >= 10) cal.offset_m[k - 10] = value;
      rig.send(cal);
      Command start;
      start.command = static_cast<std::uint8_t>(CommandCode::Start);
      rig.send(start);
      rig.tick(8);
      check_disabled_by(rig, Fault::NonFinite, "camera");
    }
    RuntimeRig rig;
    CHECK_TRUE(rig.runtime.configure(safety_loop_config(vf::runtime::VisionMode::Off)).ok());
    TaskUpload chunk;
    chunk.part = static_cast<std::uint8_t>(TaskPart::Vertices);
    chunk.chunk_count = 2;
    chunk.vertices[1][2] = value;
    rig.send(chunk);
    rig.tick();
    check_disabled_by(rig, Fault::NonFinite, "task vertex");
  }
}

TEST(SafetyLoop, testThatNonFiniteConfigurationIsRefusedOrLatchesAtTheFirstTick) {
  for (const Real value : kNonFinite) {
    for (int which = 0; which < 3; ++which) {
      RuntimeRig rig;
      vf::runtime::ControllerConfig c = safety_loop_config(vf::runtime::VisionMode::Off);
      if (which == 0) c.sensing.axis[1].counts_per_m = value;
      if (which == 1) c.sensing.calibration(1, 1) = value;
      if (which == 2) c.sensing.sensor_to_base(2, 2) = value;
      rig.force.set_code(1, 5);
      rig.set_position_counts(1, 1, 1);
      if (!rig.runtime.configure(c).ok()) continue;  // refused with a named field: safe
      rig.tick();
      // Accepted: whatever reached the state that cannot be computed with
      // latched the fault, with the PWM at 0. (A huge counts_per_m gives a
      // tiny, finite position: nothing to latch.)
      const auto& st = rig.runtime.controller().state();
      const bool computable = vf::safety::is_computable(st.sensed.x_m) && vf::safety::is_computable(st.sensed.v_mps) &&
                              vf::safety::is_computable(st.sensed.f_n);
      if (!computable) check_disabled_by(rig, Fault::NonFinite, "configuration");
      CHECK_FALSE(rig.motors.enabled());
      for (std::size_t i = 0; i < 3; ++i) CHECK_EQUAL(0.0F, rig.motors.duty(i));
    }
  }
}

TEST(SafetyLoop, testThatDenormalInputsKeepEveryOutputFinite) {
  for (const Real value : kDenormal) {
    for (int k = 0; k < 7; ++k) {
      auto rig = running();
      rig->send(measurement_with(k, value, 2, rig->clock.now_us()));
      rig->tick(3);
      const auto& s = rig->runtime.controller().state();
      CHECK_TRUE(vf::is_finite(s.v_command_mps) && vf::is_finite(s.duty) && vf::is_finite(s.servo.x_d_m));
      CHECK_EQUAL(0U, s.faults & fault_bit(Fault::NonFinite));  // a denormal is a number
    }
    for (std::uint8_t id = 1; id <= 17; ++id) {
      auto rig = running();
      rig->send(param_with(id, value));
      rig->tick(3);
      const auto& s = rig->runtime.controller().state();
      CHECK_TEXT(vf::is_finite(s.v_command_mps) && vf::is_finite(s.duty) && vf::is_finite(s.servo.x_d_m), param_name(id));
      // Whatever a tiny parameter does, the PWM is finite, and it is zero
      // unless the motors are on.
      for (std::size_t i = 0; i < 3; ++i) {
        CHECK_TEXT(vf::is_finite(rig->motors.duty(i)), param_name(id));
        if (!rig->motors.enabled()) CHECK_EQUAL_TEXT(0.0F, rig->motors.duty(i), param_name(id));
      }
    }
  }
}

namespace {

// A perfect stage: the encoders read the servo's set-point.
void follow_set_point(RuntimeRig& rig) {
  const Vec3& x_d = rig.runtime.controller().state().servo.x_d_m;
  rig.set_position_counts(static_cast<std::int32_t>(std::lround(x_d.x() * 1e6F)),
                          static_cast<std::int32_t>(std::lround(x_d.y() * 1e6F)),
                          static_cast<std::int32_t>(std::lround(x_d.z() * 1e6F)));
}

// Streams measurements at rate_hz for 0.5 s, stops, and returns how many
// ticks after the last frame the command became exactly zero (and stayed
// so for 300 ticks), or -1.
int ticks_to_zero_after_vision_stops(int rate_hz, vf::safety::VisionSafeMode mode, Real* slow_speed) {
  vf::safety::SafetyConfig safety;
  safety.vision_safe_mode = mode;
  auto rig = running(vf::runtime::VisionMode::Paper, safety);
  std::uint32_t seq = 2;
  const std::uint64_t frame_us = 1000000U / static_cast<unsigned>(rate_hz);
  std::uint64_t next_us = rig->clock.now_us();
  for (int k = 0; k < 500; ++k) {
    if (rig->clock.now_us() + rig->period_us >= next_us) {
      rig->send(on_x_axis(seq++, rig->clock.now_us(), rig->runtime.controller().state().sensed.x_m.x()));
      next_us += frame_us;
    }
    rig->tick();
    follow_set_point(*rig);
    CHECK_FALSE(rig->runtime.controller().state().v_command_mps.isZero());
    CHECK_EQUAL(0U, rig->runtime.controller().state().faults);
  }
  // The frame just sent arrives at the next tick: count from there.
  const std::uint64_t last_frame_us = next_us - frame_us + rig->period_us;
  int zero_at = -1;
  for (int k = 1; k <= 400; ++k) {
    rig->tick();
    follow_set_point(*rig);
    const auto& s = rig->runtime.controller().state();
    const int since = static_cast<int>((rig->clock.now_us() - last_frame_us) / rig->period_us);
    if (mode == vf::safety::VisionSafeMode::Stop) {
      const bool zero = s.v_command_mps.x() == 0 && s.v_command_mps.y() == 0 && s.v_command_mps.z() == 0;
      if (zero && zero_at < 0) zero_at = since;
      if (zero_at >= 0) CHECK_TRUE(zero);  // stays exactly zero
    } else if (s.reference.vision_stale && zero_at < 0) {
      zero_at = since;
      *slow_speed = s.v_command_mps.norm();
    }
  }
  const auto& s = rig->runtime.controller().state();
  CHECK_TRUE((s.faults & fault_bit(Fault::VisionStale)) != 0);
  CHECK_TRUE(rig->motors.enabled());  // hold (or slow): the servo keeps the position
  return zero_at;
}

}  // namespace

TEST(SafetyLoop, testThatStoppedVisionAt30And60HzGivesExactlyZeroWithinTheTimeoutPlusOneTick) {
  for (const int rate_hz : {30, 60}) {
    Real unused = 0;
    const int zero_at = ticks_to_zero_after_vision_stops(rate_hz, vf::safety::VisionSafeMode::Stop, &unused);
    // Stale = older than 3 frame intervals (100 ms at 30 Hz, 50 ms at 60 Hz).
    const int timeout_ticks = 3000 / rate_hz;
    CHECK_TRUE(zero_at >= 0);
    CHECK_TRUE(zero_at <= timeout_ticks + 1);
    CHECK_TRUE(zero_at >= timeout_ticks - 2);  // not earlier than about 3 frames
  }
}

TEST(SafetyLoop, testThatStaleVisionInIsotropicSlowModeMovesAtMostTheSlowSpeed) {
  Real speed = -1;
  const int at = ticks_to_zero_after_vision_stops(30, vf::safety::VisionSafeMode::IsotropicSlow, &speed);
  CHECK_TRUE(at > 0 && at <= 101);
  CHECK_TRUE(speed > 0);
  CHECK_TRUE(speed <= 0.001F * 1.0001F);
}

TEST(SafetyLoop, testThatALatchedHoldFaultHoldsThePositionAndStaysLatchedUntilCleared) {
  auto rig = running(vf::runtime::VisionMode::Off);
  push_force(*rig, 8.0F, 8.0F);  // c |f| = 57 mm/s > 50 mm/s, through the force filter
  rig->tick(40);
  const auto& s = rig->runtime.controller().state();
  CHECK_TRUE((s.faults & fault_bit(Fault::VelocityLimit)) != 0);
  CHECK_TRUE(s.reaction == vf::safety::Reaction::Hold);
  CHECK_TRUE(s.run_state == RunState::Fault);
  CHECK_TRUE(rig->motors.enabled());
  CHECK_TRUE(s.v_command_mps.isZero());
  const Vec3 x_d = s.servo.x_d_m;
  push_force(*rig, 0, 0);
  rig->tick(300);
  CHECK_TRUE((rig->runtime.controller().state().faults & fault_bit(Fault::VelocityLimit)) != 0);
  CHECK_TRUE(rig->runtime.controller().state().servo.x_d_m == x_d);  // held
  bool reported = false;
  for (const auto& f : rig->received()) {
    FaultReport fr;
    if (vf_test::payload_as(f, fr) && fr.code == vf::safety::fault_index(Fault::VelocityLimit)) {
      reported = fr.value > 0.05F && fr.tick > 0;
    }
  }
  CHECK_TRUE(reported);
  Command clear;
  clear.command = static_cast<std::uint8_t>(CommandCode::ClearFault);
  rig->send(clear);
  rig->tick();
  CHECK_EQUAL(0U, rig->runtime.controller().state().faults);
  CHECK_TRUE(rig->runtime.controller().state().run_state == RunState::Idle);
  CHECK_FALSE(rig->motors.enabled());
}

TEST(SafetyLoop, testThatStopEndsAHoldEvenWhileTheFaultCannotBeCleared) {
  auto rig = running();
  rig->tick(150);  // no new measurement: vision stale, hold
  CHECK_TRUE(rig->runtime.controller().state().reaction == vf::safety::Reaction::Hold);
  CHECK_TRUE(rig->motors.enabled());
  Command stop;
  stop.command = static_cast<std::uint8_t>(CommandCode::Stop);
  rig->send(stop);
  rig->tick();
  CHECK_FALSE(rig->motors.enabled());
  CHECK_TRUE(rig->motors.brake());
  for (std::size_t i = 0; i < 3; ++i) CHECK_EQUAL(0.0F, rig->motors.duty(i));
  rig->tick(10);
  CHECK_FALSE(rig->motors.enabled());  // stays off
  CHECK_TRUE((rig->runtime.controller().state().faults & fault_bit(Fault::VisionStale)) != 0);
}

TEST(SafetyLoop, testThatClearFaultIsRefusedWhileTheCausePersists) {
  auto rig = running(vf::runtime::VisionMode::Off);
  rig->force.set_status(vf::hal::kForceTimeout);
  rig->tick(3);
  check_disabled_by(*rig, Fault::ForceTimeout, "force timeout");
  Command clear;
  clear.command = static_cast<std::uint8_t>(CommandCode::ClearFault);
  rig->send(clear);
  rig->tick();
  bool refused = false;
  for (const auto& f : rig->received()) {
    Nack n;
    refused = refused || (vf_test::payload_as(f, n) && n.reason == static_cast<std::uint8_t>(NackReason::Faulted));
  }
  CHECK_TRUE(refused);
  CHECK_TRUE(rig->runtime.controller().state().run_state == RunState::Fault);
  CHECK_FALSE(rig->motors.enabled());
}

TEST(SafetyLoop, testThatAnEncoderJumpDisablesTheMotorsInTheSameTick) {
  auto rig = running(vf::runtime::VisionMode::Off);
  rig->encoders.advance(1, 2000);  // 2 mm in 1 ms
  rig->tick();
  check_disabled_by(*rig, Fault::EncoderJump, "encoder jump");
  CHECK_EQUAL(1, rig->runtime.controller().faults().record(Fault::EncoderJump).axis);
}

TEST(SafetyLoop, testThatALateTickIsALoopOverrun) {
  auto rig = running(vf::runtime::VisionMode::Off);
  rig->clock.advance_us(1000);  // this tick starts 2 periods after the last
  rig->tick();
  check_disabled_by(*rig, Fault::LoopOverrun, "overrun");
}

TEST(SafetyLoop, testThatABurstOfBadFramesOnTheLinkHoldsTheRobot) {
  auto rig = running(vf::runtime::VisionMode::Off);
  vf_test::Bytes bad = vf_test::frame_of(on_x_axis(9, 0), 40);
  bad[3] ^= 0x10;  // a flipped bit: the CRC fails
  for (int i = 0; i < 4; ++i) (void)rig->serial.push_rx(bad.data(), bad.size());
  rig->tick();
  const auto& s = rig->runtime.controller().state();
  CHECK_TRUE((s.faults & fault_bit(Fault::VisionBadFrames)) != 0);
  CHECK_TRUE(s.reaction == vf::safety::Reaction::Hold);
  CHECK_TRUE(rig->motors.enabled());
  CHECK_TRUE(s.v_command_mps.isZero());
}

TEST(SafetyLoop, testThatHostSilenceHoldsTheRobotWhenEnabled) {
  vf::safety::SafetyConfig safety;
  safety.host_silence_s = 0.05F;
  auto rig = running(vf::runtime::VisionMode::Off, safety);
  rig->tick(40);
  CHECK_EQUAL(0U, rig->runtime.controller().state().faults);
  rig->tick(20);
  CHECK_TRUE((rig->runtime.controller().state().faults & fault_bit(Fault::HostSilence)) != 0);
  CHECK_TRUE(rig->motors.enabled());
}

TEST(SafetyLoop, testThatAMeasurementOutsideTheWorkspaceIsNeverUsed) {
  auto rig = running();
  TrackerMeasurement m = on_x_axis(2, rig->clock.now_us());
  m.point[1] = 0.3F;
  rig->send(m);
  rig->tick(2);  // received, then handed to the controller at the next tick
  const auto& s = rig->runtime.controller().state();
  CHECK_TRUE((s.faults & fault_bit(Fault::PathInvalid)) != 0);
  CHECK_TRUE(s.v_command_mps.isZero());
  CHECK_FALSE(s.reference.vision.valid && s.reference.vision.sequence == 2);  // the refused point is not held
}

TEST(SafetyLoop, testThatATaskPathOutsideTheWorkspaceIsRefused) {
  RuntimeRig rig;
  CHECK_TRUE(rig.runtime.configure(safety_loop_config(vf::runtime::VisionMode::Off)).ok());
  const float vertices[2][3] = {{0, 0, 0}, {0, 0.5F, 0}};
  TaskUpload part;
  part.part = static_cast<std::uint8_t>(TaskPart::Begin);
  part.header.segment_count = 1;
  part.header.vertex_count = 2;
  part.header.c = 0.005F;
  rig.send(part);
  part.part = static_cast<std::uint8_t>(TaskPart::Segment);
  part.segment.kind = static_cast<std::uint8_t>(WireFixtureKind::Curve);
  rig.send(part);
  part.part = static_cast<std::uint8_t>(TaskPart::Vertices);
  part.chunk_count = 2;
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k) part.vertices[i][k] = vertices[i][k];
  }
  rig.send(part);
  part.part = static_cast<std::uint8_t>(TaskPart::Commit);
  part.vertex_crc = vertex_crc(kCrcInit, part.vertices, 2);
  rig.send(part);
  rig.tick();
  bool refused = false;
  for (const auto& f : rig.received()) {
    Nack n;
    refused = refused || (vf_test::payload_as(f, n) && n.reason == static_cast<std::uint8_t>(NackReason::TaskInvalid) && n.detail == 1);
  }
  CHECK_TRUE(refused);
  CHECK_TRUE((rig.runtime.controller().state().faults & fault_bit(Fault::PathInvalid)) != 0);
}

TEST(SafetyLoop, testThatAWatchdogResetIsLatchedAtStartAndReportedWithItsName) {
  RuntimeRig rig(true);
  CHECK_TRUE(rig.runtime.configure(safety_loop_config(vf::runtime::VisionMode::Off)).ok());
  rig.tick();
  check_disabled_by(rig, Fault::WatchdogReset, "watchdog");
  STRCMP_EQUAL("watchdog-reset", vf::runtime::fault_name(vf::safety::fault_index(Fault::WatchdogReset)));
}
