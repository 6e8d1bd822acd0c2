// The tick as a pipeline of stages at two rates: the run-state machine's
// transitions; the fixture stage every fixture_rate_divisor-th tick while
// the servo tracks the held command in between; the fixture's own period in
// eq. (18) and in the parameter ramp; faults acting at the servo tick; the
// paper's vision mode feeding the curve fixture's reference.
#include "vf/link/runtime.hpp"

#include <vector>

#include "support/runtime_rig.hpp"

#include <CppUTest/TestHarness.h>

using namespace vf::protocol;
using vf::Real;
using vf::Vec3;
using vf::runtime::RunEvent;
using vf::runtime::RunState;
using vf_test::RuntimeRig;

namespace {

constexpr std::int32_t kBias = 100;

vf::runtime::ControllerConfig two_rate_config(std::uint16_t divisor) {
  vf::runtime::ControllerConfig c;
  c.rate_hz = 1000;
  c.fixture_rate_divisor = divisor;
  c.sensing.force_cutoff_hz = 1e6F;
  c.sensing.velocity_cutoff_hz = 1e6F;
  c.sensing.tare_samples = 5;
  c.telemetry_decimation = 1;
  c.fixture.admittance = {0.005F, 1.0F};  // isotropic: v = c f
  return c;
}

Command command(CommandCode code) {
  Command m;
  m.command = static_cast<std::uint8_t>(code);
  return m;
}

void set_force_x(RuntimeRig& rig, float fx_n) {
  for (std::size_t ch = 0; ch < 6; ++ch) rig.force.set_code(ch, kBias);
  rig.force.set_code(0, kBias + static_cast<std::int32_t>(fx_n * 1000));
}

// Configured, started, tared, and at the first tick of Running.
void start(RuntimeRig& rig, const vf::runtime::ControllerConfig& c) {
  const vf::ConfigError e = rig.runtime.configure(c);
  CHECK_TRUE_TEXT(e.ok(), e.field);
  rig.set_position_counts(50000, 0, 0);
  set_force_x(rig, 0);
  rig.send(command(CommandCode::Start));
  rig.tick(5);
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Running);
}

const vf::runtime::StateRecord& state(RuntimeRig& rig) { return rig.runtime.controller().state(); }

}  // namespace

TEST_GROUP(Pipeline){};

TEST(Pipeline, testThatNextStateHoldsEveryTransitionOfTheRunState) {
  using vf::runtime::next_state;
  const RunState all[] = {RunState::Idle, RunState::Taring, RunState::Running, RunState::Fault};
  for (const RunState s : all) {
    CHECK_TRUE(next_state(s, RunEvent::FaultLatched, RunState::Idle) == RunState::Fault);
    const RunState tared = next_state(s, RunEvent::TareDone, RunState::Running);
    CHECK_TRUE(tared == (s == RunState::Taring ? RunState::Running : s));
    const bool fault = s == RunState::Fault;
    CHECK_TRUE(next_state(s, RunEvent::Start, RunState::Running) == (fault ? s : RunState::Taring));
    CHECK_TRUE(next_state(s, RunEvent::Tare, RunState::Idle) == (fault ? s : RunState::Taring));
    CHECK_TRUE(next_state(s, RunEvent::Stop, RunState::Idle) == (fault ? s : RunState::Idle));
    CHECK_TRUE(next_state(s, RunEvent::ClearFault, RunState::Idle) == (fault ? RunState::Idle : s));
  }
}

TEST(Pipeline, testThatTheFixtureRunsEveryDivisorthTickAndTheServoHoldsItsCommandBetween) {
  RuntimeRig rig;
  start(rig, two_rate_config(10));
  set_force_x(rig, 1.0F);
  std::vector<bool> ran;
  std::vector<float> v_d;
  std::vector<float> lead;
  for (int i = 0; i < 30; ++i) {
    if (i == 13) set_force_x(rig, 2.0F);  // between fixture ticks: no effect until tick 20
    rig.tick();
    ran.push_back(state(rig).fixture_ran);
    v_d.push_back(state(rig).servo.v_d_mps.x());
    lead.push_back(state(rig).servo.x_d_m.x() - state(rig).sensed.x_m.x());
  }
  for (int i = 0; i < 30; ++i) CHECK_EQUAL_TEXT(i % 10 == 0, ran[static_cast<std::size_t>(i)], "fixture_ran");
  // v = c f: 5 mm/s at 1 N, held through tick 19, 10 mm/s from tick 20.
  for (int i = 0; i < 20; ++i) DOUBLES_EQUAL(0.005, static_cast<double>(v_d[static_cast<std::size_t>(i)]), 1e-7);
  for (int i = 20; i < 30; ++i) DOUBLES_EQUAL(0.010, static_cast<double>(v_d[static_cast<std::size_t>(i)]), 1e-7);
  // The tool is held still (scripted encoders), so the set-point moves on by
  // v_d T at every servo tick, not in steps of 10 T.
  for (int i = 1; i < 20; ++i) {
    DOUBLES_EQUAL(0.005 * 0.001, static_cast<double>(lead[static_cast<std::size_t>(i)] - lead[static_cast<std::size_t>(i - 1)]),
                  1e-8);  // float's spacing at 0.05 m is 3.7 nm
  }
}

TEST(Pipeline, testThatTheFixtureStageIntegratesWithItsOwnPeriod) {
  RuntimeRig rig;
  CHECK_TRUE(rig.runtime.configure(two_rate_config(10)).ok());
  DOUBLES_EQUAL(0.001, static_cast<double>(rig.runtime.controller().period_s()), 1e-9);
  DOUBLES_EQUAL(0.010, static_cast<double>(rig.runtime.controller().fixture_period_s()), 1e-9);
  // T of eq. (18) is the fixture stage's period.
  DOUBLES_EQUAL(0.010, static_cast<double>(rig.runtime.controller().fixture_config().control_period_s), 1e-9);
  CHECK_TRUE(rig.runtime.configure(two_rate_config(1)).ok());
  DOUBLES_EQUAL(0.001, static_cast<double>(rig.runtime.controller().fixture_config().control_period_s), 1e-9);
}

TEST(Pipeline, testThatTheDivisorIsCheckedAgainstItsRow) {
  RuntimeRig rig;
  vf::ConfigError e = rig.runtime.configure(two_rate_config(0));
  CHECK_FALSE(e.ok());
  STRCMP_EQUAL("fixture_rate_divisor", e.field);
  e = rig.runtime.configure(two_rate_config(101));
  CHECK_FALSE(e.ok());
  CHECK_TRUE(rig.runtime.configure(two_rate_config(100)).ok());
}

TEST(Pipeline, testThatAParameterRampCountsFixtureTicks) {
  RuntimeRig rig;
  vf::runtime::ControllerConfig c = two_rate_config(10);
  c.param_ramp_s = 0.05F;  // 5 fixture ticks of 10 ms
  start(rig, c);
  set_force_x(rig, 1.0F);
  ParamSet p;
  p.entries[p.count++] = {static_cast<std::uint8_t>(ParamId::AdmittanceC), 0.010F};
  rig.send(p);
  std::vector<float> v_d;
  for (int i = 0; i < 60; ++i) {
    rig.tick();
    v_d.push_back(state(rig).servo.v_d_mps.x());
  }
  // 1/5 of the way per fixture tick: 6, 7, 8, 9, 10 mm/s at ticks 0, 10, ..., 40.
  for (int k = 0; k < 5; ++k) {
    const double expected = 0.005 + 0.001 * (k + 1);
    DOUBLES_EQUAL(expected, static_cast<double>(v_d[static_cast<std::size_t>(10 * k)]), 1e-6);
    DOUBLES_EQUAL(expected, static_cast<double>(v_d[static_cast<std::size_t>(10 * k + 9)]), 1e-6);
  }
  DOUBLES_EQUAL(0.010, static_cast<double>(v_d[55]), 1e-6);
}

TEST(Pipeline, testThatAFaultDisablesTheMotorsAtTheServoTickNotTheNextFixtureTick) {
  RuntimeRig rig;
  start(rig, two_rate_config(10));
  set_force_x(rig, 1.0F);
  rig.tick(3);
  CHECK_TRUE(rig.motors.enabled());
  CHECK_FALSE(state(rig).fixture_ran);
  rig.encoders.set_status(vf::hal::kEncoderFault);
  rig.tick();
  CHECK_FALSE(state(rig).fixture_ran);
  CHECK_TRUE(state(rig).run_state == RunState::Fault);
  CHECK_FALSE(rig.motors.enabled());
  CHECK_TRUE(rig.motors.brake());
}

// Every supervisor check of the sensed data runs at every servo tick, not
// only at fixture ticks: a bad input faults at the servo tick it arrives
// (the bound is 0 ticks), the motors off there. Each servo-only tick of one
// fixture period, for each kind of bad input.
TEST(Pipeline, testThatABadInputFaultsAtTheServoOnlyTickItArrives) {
  enum class Bad { CodeOutOfRange, CodeOnTheRail, EncoderJump, EncoderFault, ForceTimeout };
  const Bad kinds[] = {Bad::CodeOutOfRange, Bad::CodeOnTheRail, Bad::EncoderJump, Bad::EncoderFault,
                       Bad::ForceTimeout};
  const vf::safety::Fault expected[] = {vf::safety::Fault::ForceOutOfRange, vf::safety::Fault::ForceSaturated,
                                        vf::safety::Fault::EncoderJump, vf::safety::Fault::Encoder,
                                        vf::safety::Fault::ForceTimeout};
  for (std::size_t k = 0; k < 5; ++k) {
    for (int phase = 1; phase < 10; ++phase) {
      RuntimeRig rig;
      start(rig, two_rate_config(10));
      set_force_x(rig, 0.5F);
      // To a fixture tick, then on to the servo-only tick before `phase`.
      for (int i = 0; i < 10 && !state(rig).fixture_ran; ++i) rig.tick();
      CHECK_TRUE(state(rig).fixture_ran);
      rig.tick(phase - 1);
      CHECK_EQUAL(0U, state(rig).faults);
      switch (kinds[k]) {
        case Bad::CodeOutOfRange: rig.force.set_code(5, 9000000); break;
        case Bad::CodeOnTheRail: rig.force.set_code(3, 8388607); break;
        case Bad::EncoderJump: rig.set_position_counts(50000 + 20000, 0, 0); break;  // 20 mm in 1 ms
        case Bad::EncoderFault: rig.encoders.set_status(vf::hal::kEncoderFault); break;
        case Bad::ForceTimeout: rig.force.set_status(vf::hal::kForceTimeout); break;
      }
      rig.tick();
      CHECK_FALSE(state(rig).fixture_ran);
      CHECK_TRUE((state(rig).faults & vf::safety::fault_bit(expected[k])) != 0);
      CHECK_TRUE(state(rig).run_state == RunState::Fault);
      CHECK_FALSE(rig.motors.enabled());
    }
  }
}

TEST(Pipeline, testThatTheAccelerationLimitUsesTheFixturePeriod) {
  // A 0.1 m/s^2 limit: a step of 0.5 mm/s between fixture ticks is
  // 0.05 m/s^2 over 10 ms (allowed), where it would be 0.5 m/s^2 over 1 ms.
  RuntimeRig rig;
  vf::runtime::ControllerConfig c = two_rate_config(10);
  c.safety.max_acceleration_mps2 = 0.1F;
  start(rig, c);
  set_force_x(rig, 0.1F);  // 0.5 mm/s from rest
  rig.tick(20);
  CHECK_TRUE(state(rig).run_state == RunState::Running);
  CHECK_EQUAL(0U, state(rig).faults);
  set_force_x(rig, 0.3F);  // a step of 1 mm/s: 0.1 m/s^2 over 10 ms, no more
  rig.tick(20);
  CHECK_TRUE(state(rig).run_state == RunState::Running);
  set_force_x(rig, 0.6F);  // a step of 1.5 mm/s: 0.15 m/s^2
  rig.tick(20);
  CHECK_TRUE(state(rig).run_state == RunState::Fault);
  CHECK_TRUE((state(rig).faults & vf::safety::fault_bit(vf::safety::Fault::AccelerationLimit)) != 0);
}

TEST(Pipeline, testThatThePaperVisionModeFeedsTheCurveFixtureOnly) {
  RuntimeRig rig;
  vf::runtime::ControllerConfig c = two_rate_config(1);
  c.vision_mode = vf::runtime::VisionMode::Paper;
  const vf::ConfigError e = rig.runtime.configure(c);  // kind none
  CHECK_FALSE(e.ok());
  STRCMP_EQUAL("fixture.kind", e.field);
  c.fixture.kind = vf::FixtureKind::Curve;
  c.fixture.k_d = 300;
  c.fixture.admittance = {0.005F, 0.0F};
  c.vision_timeout_s = 0.5F;
  start(rig, c);
  // The measured path is the x axis through the tool: a push along +x moves
  // along it, a push along y does not move the tool at all (c_tau = 0).
  TrackerMeasurement m;
  m.sequence = 1;
  m.capture_time_us = rig.clock.now_us();
  m.point[0] = 0.05F;
  m.tangent[0] = 1;
  rig.send(m);
  set_force_x(rig, 1.0F);
  rig.tick(2);  // received, then handed to the controller at the next tick
  CHECK_EQUAL(0U, state(rig).faults);
  CHECK_FALSE(state(rig).reference.vision_stale);
  CHECK_EQUAL(1U, state(rig).reference.vision.sequence);
  CHECK_EQUAL(static_cast<int>(vf::Mode::Curve), static_cast<int>(state(rig).fixture.mode));
  DOUBLES_EQUAL(0.005, static_cast<double>(state(rig).fixture.v.x()), 1e-6);
  DOUBLES_EQUAL(0.0, static_cast<double>(state(rig).fixture.v.y()), 1e-9);
  for (std::size_t ch = 0; ch < 6; ++ch) rig.force.set_code(ch, kBias);
  rig.force.set_code(1, kBias + 1000);  // 1 N along y, on the path: no motion
  rig.tick();
  DOUBLES_EQUAL(0.0, static_cast<double>(state(rig).fixture.v.norm()), 1e-9);
}
