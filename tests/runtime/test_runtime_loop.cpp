// The whole loop from the HAL, end to end with fakes: a protocol byte stream
// uploads a task and sends measurements, scripted encoders and force give
// the PWM expected from eqs. (6), (12)-(13), (16); parameter changes are
// bumpless; faults latch; telemetry comes back decoded; a tick allocates
// nothing.
#include "vf/link/runtime.hpp"

#include <memory>

#include "support/allocation_counter.hpp"
#include "support/runtime_rig.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using namespace vf::protocol;
using vf::Real;
using vf::Vec3;
using vf::runtime::RunState;
using vf_test::RuntimeRig;

namespace {

constexpr double kC = 0.005;
constexpr double kCTau = 0.3;
constexpr double kKd = 300;
constexpr double kKp = 2000;
constexpr double kKv = 40;
constexpr double kNewtonsPerDuty = 20;
constexpr std::int32_t kBias[6] = {100, -50, 20, 0, 0, 0};

vf::runtime::ControllerConfig loop_config() {
  vf::runtime::ControllerConfig c;
  c.rate_hz = 1000;
  c.sensing.force_cutoff_hz = 1e6F;     // unfiltered, so the expectation is exact
  c.sensing.velocity_cutoff_hz = 1e6F;
  c.sensing.tare_samples = 5;
  c.servo.gains.k_p.setConstant(static_cast<Real>(kKp));
  c.servo.gains.k_v.setConstant(static_cast<Real>(kKv));
  c.servo.newtons_per_duty.setConstant(static_cast<Real>(kNewtonsPerDuty));
  c.telemetry_decimation = 1;
  c.param_ramp_s = 0.05F;
  return c;
}

Command command(CommandCode code) {
  Command m;
  m.command = static_cast<std::uint8_t>(code);
  return m;
}

ParamSet params(std::initializer_list<ParamEntry> entries) {
  ParamSet p;
  for (const ParamEntry& e : entries) p.entries[p.count++] = e;
  return p;
}

ParamEntry param(ParamId id, float value) { return {static_cast<std::uint8_t>(id), value}; }

// Queues the whole upload of a one-segment task (vf::protocol::task_part).
void upload(RuntimeRig& rig, const WireSegment& segment, const std::vector<Vec3>& vertices,
            std::uint16_t task_id = 7) {
  std::unique_ptr<float[][3]> v(new float[vertices.size()][3]);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) v[i][k] = vertices[i](k);
  }
  TaskPlan plan;
  plan.header.task_id = task_id;
  plan.header.segment_count = 1;
  plan.header.vertex_count = static_cast<std::uint16_t>(vertices.size());
  plan.header.c = static_cast<float>(kC);
  plan.segments = &segment;
  plan.vertices = v.get();
  for (std::size_t k = 0; k < task_part_count(plan); ++k) rig.send(task_part(plan, k));
}

WireSegment curve_segment() {
  WireSegment s;
  s.kind = static_cast<std::uint8_t>(WireFixtureKind::Curve);
  s.c_tau = static_cast<float>(kCTau);
  s.k_d = static_cast<float>(kKd);
  return s;
}

// Force codes for a force f (N) on top of the bias, default 1 mN/code matrix.
void set_force(RuntimeRig& rig, double fx, double fy, double fz) {
  rig.force.set_code(0, kBias[0] + static_cast<std::int32_t>(std::lround(fx * 1000)));
  rig.force.set_code(1, kBias[1] + static_cast<std::int32_t>(std::lround(fy * 1000)));
  rig.force.set_code(2, kBias[2] + static_cast<std::int32_t>(std::lround(fz * 1000)));
}

void set_bias_only(RuntimeRig& rig) {
  for (int i = 0; i < 6; ++i) rig.force.set_code(static_cast<std::size_t>(i), kBias[i]);
}

std::size_t count_of(const std::vector<vf_test::DecodedFrame>& frames, MessageId id) {
  std::size_t n = 0;
  for (const auto& f : frames) n += f.id == static_cast<std::uint8_t>(id) ? 1 : 0;
  return n;
}

// Configures, uploads the curve along x from 0 to 0.1 m, starts and tares,
// with the tool held at (x, y) um.
void start_on_curve(RuntimeRig& rig, std::int32_t x_um, std::int32_t y_um) {
  const vf::ConfigError e = rig.runtime.configure(loop_config());
  CHECK_TRUE_TEXT(e.ok(), e.field);
  rig.set_position_counts(x_um, y_um, 0);
  set_bias_only(rig);
  upload(rig, curve_segment(), {Vec3(0, 0, 0), Vec3(0.1F, 0, 0)});
  rig.send(command(CommandCode::Start));
  rig.tick();  // handles the stream; the tare begins
  const auto replies = rig.received();
  CHECK_EQUAL(5U, count_of(replies, MessageId::Ack));
  CHECK_EQUAL(0U, count_of(replies, MessageId::Nack));
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Taring);
  rig.tick(4);  // the other four tare samples
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Running);
  CHECK_FALSE(rig.motors.enabled());
  CHECK_TRUE(rig.motors.brake());
}

// Eqs. (12)-(13) and (6) for the x-axis curve at (x, y), in double.
Vec3 expected_curve_velocity(double y, double fx, double fy, double c, double c_tau) {
  const double ex = 0, ey = -y;  // e = p(s_hat) - x_a
  const double sgn = fx > 0 ? 1 : (fx < 0 ? -1 : 0);
  const double dx = sgn + kKd * ex, dy = kKd * ey;
  const double norm = std::sqrt(dx * dx + dy * dy);
  const double ux = dx / norm, uy = dy / norm;
  const double uf = ux * fx + uy * fy;
  const double vx = c * (c_tau * fx + (1 - c_tau) * ux * uf);
  const double vy = c * (c_tau * fy + (1 - c_tau) * uy * uf);
  return Vec3(static_cast<Real>(vx), static_cast<Real>(vy), 0);
}

}  // namespace

TEST_GROUP(RuntimeLoop){};

TEST(RuntimeLoop, testThatUploadedCurveTaskGivesThePwmOfTheEquations) {
  RuntimeRig rig;
  start_on_curve(rig, 50000, 1000);  // x_a = (0.05, 0.001, 0) m
  set_force(rig, 1.0, 0.5, 0);
  rig.tick();
  const auto& s = rig.runtime.controller().state();
  CHECK_TRUE(s.run_state == RunState::Running);
  const Vec3 v = expected_curve_velocity(0.001, 1.0, 0.5, kC, kCTau);
  for (int i = 0; i < 3; ++i) DOUBLES_EQUAL(static_cast<double>(v(i)), static_cast<double>(s.fixture.v(i)), 1e-8);
  // First running tick from rest: x_d = x + v T and x' = 0, so eq. (16)
  // gives u = k_p v T + k_v v.
  for (int i = 0; i < 3; ++i) {
    const double u = kKp * static_cast<double>(v(i)) * 0.001 + kKv * static_cast<double>(v(i));
    DOUBLES_EQUAL(u / kNewtonsPerDuty, static_cast<double>(rig.motors.duty(static_cast<std::size_t>(i))), 1e-7);
  }
  CHECK_TRUE(rig.motors.enabled());
  CHECK_FALSE(rig.motors.brake());
  // Telemetry of that tick comes back decoded with the same numbers.
  const auto frames = rig.received();
  Telemetry t;
  CHECK_TRUE(vf_test::payload_as(frames.back(), t));
  CHECK_EQUAL(s.tick, t.tick);
  CHECK_EQUAL(static_cast<unsigned>(RunState::Running), t.run_state);
  CHECK_EQUAL(rig.motors.duty(1), t.duty[1]);
  DOUBLES_EQUAL(-0.001, static_cast<double>(t.error_m[1]), 1e-9);
  DOUBLES_EQUAL(0.05, static_cast<double>(t.s_hat_m), 1e-7);
  CHECK_EQUAL(2U, t.path_vertices);
  CHECK_TRUE((t.flags & kTelemetryMotorsEnabled) != 0);
}

TEST(RuntimeLoop, testThatServoTracksTheIntegratedSetPointOverManyTicks) {
  RuntimeRig rig;
  start_on_curve(rig, 50000, 0);
  set_force(rig, 2.0, 0, 0);  // along the path: v = c f = 10 mm/s on x
  // The axis moves exactly as commanded, 10 um per tick.
  for (int k = 0; k < 50; ++k) {
    rig.tick();
    const auto& s = rig.runtime.controller().state();
    DOUBLES_EQUAL(0.01, static_cast<double>(s.fixture.v.x()), 1e-7);
    rig.encoders.advance(0, 10);
    // x_d leads x by v T each tick: u = k_p v T + k_v (v - x').
    if (k > 1) {
      const double u = kKp * 1e-5 + kKv * (0.01 - static_cast<double>(s.sensed.v_mps.x()));
      DOUBLES_EQUAL(u / kNewtonsPerDuty, static_cast<double>(rig.motors.duty(0)), 2e-4);
    }
  }
}

namespace {

struct ChangeSteps {
  double max_duty_step = 0;  // largest tick-to-tick change of duty(y)
  double max_v_step = 0;     // and of the commanded v_y
  double v_final = 0;
};

// Runs 20 ticks, changes c and c_tau, runs 100 more, and measures the
// largest tick-to-tick steps from the tick before the change on.
ChangeSteps run_parameter_change(float ramp_s, std::initializer_list<ParamEntry> change = {}) {
  RuntimeRig rig;
  start_on_curve(rig, 50000, 500);
  rig.send(params({param(ParamId::ParamRampS, ramp_s)}));
  set_force(rig, 1.0, 0.8, 0);
  rig.tick(20);
  ChangeSteps r;
  double last_duty = static_cast<double>(rig.motors.duty(1));
  double last_v = static_cast<double>(rig.runtime.controller().state().fixture.v.y());
  if (change.size() == 0) {
    rig.send(params({param(ParamId::AdmittanceC, 0.01F), param(ParamId::CTau, 0.8F)}));
  } else {
    rig.send(params(change));
  }
  for (int k = 0; k < 100; ++k) {
    rig.tick();
    const double d = static_cast<double>(rig.motors.duty(1));
    const double v = static_cast<double>(rig.runtime.controller().state().fixture.v.y());
    r.max_duty_step = std::fmax(r.max_duty_step, std::fabs(d - last_duty));
    r.max_v_step = std::fmax(r.max_v_step, std::fabs(v - last_v));
    last_duty = d;
    last_v = v;
  }
  r.v_final = last_v;
  return r;
}

}  // namespace

TEST(RuntimeLoop, testThatMidRunParameterChangeIsBumpless) {
  const ChangeSteps ramped = run_parameter_change(0.05F);  // 50 ticks
  const ChangeSteps step = run_parameter_change(0);
  // Both end on the new law.
  const Vec3 v_new = expected_curve_velocity(0.0005, 1.0, 0.8, 0.01, 0.8);
  DOUBLES_EQUAL(static_cast<double>(v_new.y()), ramped.v_final, 1e-7);
  DOUBLES_EQUAL(static_cast<double>(v_new.y()), step.v_final, 1e-7);
  // Without the ramp the command jumps by the whole change in one tick; with
  // it, c and c_tau each move 1/50 of their change per tick. v is bilinear
  // in (c, c_tau), so its steps are not all equal: at least the mean step,
  // at most twice it.
  const Vec3 v_old = expected_curve_velocity(0.0005, 1.0, 0.8, kC, kCTau);
  const double change = static_cast<double>(v_new.y() - v_old.y());
  DOUBLES_EQUAL(std::fabs(change), step.max_v_step, 1e-6);
  CHECK_TRUE(ramped.max_v_step >= std::fabs(change) / 50);
  CHECK_TRUE(ramped.max_v_step <= 2 * std::fabs(change) / 50);
  // The duty follows: the k_v feed-forward jump of the step is gone. What
  // remains per tick is the set-point's own advance (k_p v T / newtons).
  const double lead_step = kKp * std::fabs(static_cast<double>(v_new.y())) * 0.001 / kNewtonsPerDuty;
  CHECK_TRUE(step.max_duty_step > kKv * std::fabs(change) / kNewtonsPerDuty);
  CHECK_TRUE(ramped.max_duty_step < kKv * 2 * std::fabs(change) / kNewtonsPerDuty / 50 + lead_step * 1.01);
  CHECK_TRUE(ramped.max_duty_step < 0.1 * step.max_duty_step);
}

TEST(RuntimeLoop, testThatMidRunKdChangeIsBumplessOnACurve) {
  const ChangeSteps ramped = run_parameter_change(0.05F, {param(ParamId::KD, 50)});
  const ChangeSteps step = run_parameter_change(0, {param(ParamId::KD, 50)});
  // e = -0.5 mm: k_d 300 -> 50 turns delta from (1, -0.15) to (1, -0.025).
  const auto v_with = [](double k_d) {
    const double dy = -k_d * 0.0005, n = std::sqrt(1 + dy * dy), ux = 1 / n, uy = dy / n;
    const double uf = ux * 1.0 + uy * 0.8;
    return kC * (kCTau * 0.8 + (1 - kCTau) * uy * uf);
  };
  DOUBLES_EQUAL(v_with(50), ramped.v_final, 1e-7);
  DOUBLES_EQUAL(v_with(50), step.v_final, 1e-7);
  const double change = std::fabs(v_with(50) - v_with(300));
  DOUBLES_EQUAL(change, step.max_v_step, 1e-6);
  CHECK_TRUE(ramped.max_v_step < 2 * change / 50);
}

TEST(RuntimeLoop, testThatServoGainChangeMidRunIsBumpless) {
  RuntimeRig rig;
  start_on_curve(rig, 50000, 0);
  set_force(rig, 0, 0, 0);
  rig.tick(5);
  // The axis lags 0.3 mm behind its set-point: hold x while x_d runs ahead.
  set_force(rig, 1.0, 0, 0);
  rig.tick(30);
  const double before = static_cast<double>(rig.motors.duty(0));
  rig.send(params({param(ParamId::ServoKp, 8000), param(ParamId::ServoKv, 10)}));
  rig.tick();
  const double after = static_cast<double>(rig.motors.duty(0));
  // One tick more of the set-point moves u by k_p' v T + (change of the
  // k_v term); bounded, where without the transfer the k_p jump alone would
  // add (8000 - 2000) (x_d - x) / 20.
  const double jump_without_transfer = (8000.0 - kKp) * 30 * 5e-6 / kNewtonsPerDuty;
  CHECK_TRUE(std::fabs(after - before) < 0.1 * jump_without_transfer);
}

// The curve fixture on the tracker's measurements (VisionMode::Paper).
vf::runtime::ControllerConfig paper_config() {
  vf::runtime::ControllerConfig c = loop_config();
  c.vision_mode = vf::runtime::VisionMode::Paper;
  c.fixture.kind = vf::FixtureKind::Curve;
  c.vision_timeout_s = 0.1F;
  c.fixture.admittance = {static_cast<Real>(kC), static_cast<Real>(kCTau)};
  c.fixture.k_d = static_cast<Real>(kKd);
  return c;
}

TEST(RuntimeLoop, testThatPaperModeUsesTheMeasuredTangentAndOffset) {
  RuntimeRig rig;
  CHECK_TRUE(rig.runtime.configure(paper_config()).ok());
  rig.set_position_counts(50000, 1000, 0);
  set_bias_only(rig);
  // Camera: 0.1 mm per pixel, image axes = base axes, origin at 0.
  CameraCalibration cal;
  cal.metres_per_pixel = 1e-4F;
  rig.send(cal);
  rig.send(command(CommandCode::Start));
  rig.tick(5);
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Running);
  // The tracker sees the path at pixel (500, 0) heading along +u.
  TrackerMeasurement m;
  m.sequence = 1;
  m.frame = static_cast<std::uint8_t>(MeasurementFrame::Pixels);
  m.point[0] = 500;
  m.tangent[0] = 1;
  rig.send(m);
  set_force(rig, 1.0, 0.5, 0);
  rig.tick(2);  // received, then handed to the controller at the next tick
  const auto& s = rig.runtime.controller().state();
  CHECK_FALSE(s.reference.vision_stale);
  const Vec3 v = expected_curve_velocity(0.001, 1.0, 0.5, kC, kCTau);
  for (int i = 0; i < 3; ++i) DOUBLES_EQUAL(static_cast<double>(v(i)), static_cast<double>(s.fixture.v(i)), 1e-8);
  DOUBLES_EQUAL(-0.001, static_cast<double>(s.fixture.error.y()), 1e-8);
  // No new measurement for longer than the timeout: hold still.
  rig.tick(101);
  CHECK_TRUE(rig.runtime.controller().state().reference.vision_stale);
  CHECK_TRUE(rig.runtime.controller().state().fixture.v.isZero());
  CHECK_EQUAL(1U, rig.runtime.controller().state().reference.vision.sequence);
}

// A tracker measurement is decoded on the tick its frame arrives and handed
// to the controller at the next (docs/protocol.md, TrackerMeasurement), with
// the time it was received. A frame behind it in the same poll hands it over
// first, so none is reordered or lost; a refused one is answered on the
// tick it is handed over.
TEST(RuntimeLoop, testThatATrackerMeasurementReachesTheControllerAtTheTickAfterItsFrame) {
  RuntimeRig rig;
  CHECK_TRUE(rig.runtime.configure(paper_config()).ok());
  rig.set_position_counts(50000, 1000, 0);
  set_bias_only(rig);
  rig.send(command(CommandCode::Start));
  rig.tick(5);
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Running);
  const auto& vision = rig.runtime.controller().reference().input();
  auto measurement = [](std::uint32_t sequence) {
    TrackerMeasurement m;
    m.sequence = sequence;
    m.point[0] = 0.005F;
    m.tangent[0] = 1;
    return m;
  };
  (void)rig.received();
  rig.send(measurement(1));
  rig.tick();
  const std::uint64_t arrived_us = rig.clock.now_us();
  CHECK_FALSE(vision.latest().valid);
  rig.tick();
  CHECK_TRUE(vision.latest().valid);
  CHECK_EQUAL(1U, vision.latest().sequence);
  CHECK_EQUAL(arrived_us, vision.latest().received_us);
  // Two measurements and a request in one poll: the first is handed over
  // when the second completes, the second when the request does, in order
  // (the vision detector would refuse 2 after 3 as old).
  const std::uint32_t changes = vision.changes();
  rig.send(measurement(2));
  rig.send(measurement(3));
  rig.send(params({param(ParamId::CTau, 0.25F)}));
  rig.tick();
  CHECK_EQUAL(3U, vision.latest().sequence);
  CHECK_EQUAL(changes + 2, vision.changes());
  CHECK_EQUAL(0U, rig.runtime.controller().vision_detector().counters().measurements_refused);
  CHECK_EQUAL(0U, rig.runtime.link().counters().nacks_sent);
  std::size_t acks = 0;
  for (const auto& f : rig.received()) acks += f.id == static_cast<std::uint8_t>(MessageId::Ack) ? 1U : 0U;
  CHECK_EQUAL(1U, acks);
  // A duplicate: received, then refused (OutOfSequence) at the next tick.
  rig.send(measurement(3));
  rig.tick();
  CHECK_EQUAL(0U, rig.runtime.link().counters().nacks_sent);
  rig.tick();
  CHECK_EQUAL(1U, rig.runtime.link().counters().nacks_sent);
  bool refused = false;
  for (const auto& f : rig.received()) {
    Nack n;
    if (!vf_test::payload_as(f, n)) continue;
    refused = n.acked_id == static_cast<std::uint8_t>(MessageId::TrackerMeasurement) &&
              n.acked_sequence == rig.host_sequence - 1 &&
              n.reason == static_cast<std::uint8_t>(NackReason::OutOfSequence);
  }
  CHECK_TRUE(refused);
  CHECK_EQUAL(3U, vision.latest().sequence);
}

TEST(RuntimeLoop, testThatAccumulateModeBuildsThePathFromMeasurements) {
  RuntimeRig rig;
  vf::runtime::ControllerConfig c = loop_config();
  c.vision_mode = vf::runtime::VisionMode::Accumulate;
  c.accumulate_spacing_m = 0.0009F;
  c.fixture.kind = vf::FixtureKind::Curve;
  c.fixture.admittance = {static_cast<Real>(kC), static_cast<Real>(kCTau)};
  c.fixture.k_d = static_cast<Real>(kKd);
  CHECK_TRUE(rig.runtime.configure(c).ok());
  rig.set_position_counts(2500, 1000, 0);
  set_bias_only(rig);
  rig.send(command(CommandCode::Start));
  rig.tick(5);
  for (int i = 0; i <= 10; ++i) {
    TrackerMeasurement m;
    m.sequence = static_cast<std::uint32_t>(i);
    m.point[0] = 0.0005F * static_cast<float>(i);  // every other one is too close
    m.tangent[0] = 1;
    rig.send(m);
    rig.tick();
  }
  rig.tick();  // the last measurement reaches the controller at the tick after its frame
  const vf::Path& path = rig.runtime.controller().path();
  CHECK_EQUAL(6U, path.size());
  DOUBLES_EQUAL(0.005, static_cast<double>(path.vertex(5).x()), 1e-7);
  set_force(rig, 1.0, 0.5, 0);
  rig.tick();
  const Vec3 v = expected_curve_velocity(0.001, 1.0, 0.5, kC, kCTau);
  DOUBLES_EQUAL(static_cast<double>(v.y()), static_cast<double>(rig.runtime.controller().state().fixture.v.y()), 1e-8);
}

TEST(RuntimeLoop, testThatChunkedSerialInputGivesTheSameRun) {
  RuntimeRig whole;
  start_on_curve(whole, 50000, 1000);
  RuntimeRig chunked;
  chunked.serial.set_max_read(3);
  CHECK_TRUE(chunked.runtime.configure(loop_config()).ok());
  chunked.set_position_counts(50000, 1000, 0);
  set_bias_only(chunked);
  upload(chunked, curve_segment(), {Vec3(0, 0, 0), Vec3(0.1F, 0, 0)});
  chunked.send(command(CommandCode::Start));
  const std::size_t bytes = chunked.serial.rx_pending();
  std::size_t ticks = 0;
  while (chunked.serial.rx_pending() > 0) {
    chunked.tick();
    ++ticks;
  }
  CHECK_EQUAL((bytes + 2) / 3, ticks);
  chunked.tick(5);
  CHECK_TRUE(chunked.runtime.controller().state().run_state == RunState::Running);
  set_force(whole, 1.0, 0.5, 0);
  set_force(chunked, 1.0, 0.5, 0);
  whole.tick();
  chunked.tick();
  for (std::size_t i = 0; i < 3; ++i) CHECK_EQUAL(whole.motors.duty(i), chunked.motors.duty(i));
}

TEST(RuntimeLoop, testThatBadRequestsAreRefusedWithAReason) {
  RuntimeRig rig;
  start_on_curve(rig, 50000, 0);
  // While running: no upload, no vision-mode change; unknown parameter;
  // all-or-nothing.
  TaskUpload begin;
  begin.part = static_cast<std::uint8_t>(TaskPart::Begin);
  begin.header.segment_count = 1;
  rig.send(begin);
  rig.send(params({param(ParamId::VisionMode, 1)}));
  rig.send(params({param(ParamId::AdmittanceC, 0.002F), {99, 1.0F}}));
  rig.send(params({param(ParamId::CTau, 1.5F)}));
  rig.tick();
  std::vector<Nack> nacks;
  for (const auto& f : rig.received()) {
    Nack n;
    if (vf_test::payload_as(f, n)) nacks.push_back(n);
  }
  CHECK_EQUAL(4U, nacks.size());
  CHECK_EQUAL(static_cast<unsigned>(NackReason::Busy), nacks[0].reason);
  CHECK_EQUAL(static_cast<unsigned>(NackReason::Busy), nacks[1].reason);
  CHECK_EQUAL(static_cast<unsigned>(NackReason::UnknownParam), nacks[2].reason);
  CHECK_EQUAL(1U, nacks[2].detail);
  CHECK_EQUAL(static_cast<unsigned>(NackReason::OutOfRange), nacks[3].reason);
  CHECK_EQUAL(static_cast<Real>(kC), rig.runtime.controller().fixture_config().admittance.c);

  // Stopped: a vertex CRC that does not match refuses the commit, and Start
  // then has no task.
  rig.send(command(CommandCode::Stop));
  rig.tick();
  (void)rig.received();
  upload(rig, curve_segment(), {Vec3(0, 0, 0), Vec3(0.1F, 0, 0)});
  // Corrupt the commit's CRC: re-send a commit with a wrong one.
  TaskUpload commit;
  commit.part = static_cast<std::uint8_t>(TaskPart::Commit);
  commit.task_id = 7;
  commit.vertex_crc = 0x1234;
  rig.send(commit);
  rig.tick();
  (void)rig.received();
  upload(rig, curve_segment(), {Vec3(0, 0, 0), Vec3(0, 0, 0)});  // a repeated vertex
  rig.send(command(CommandCode::Start));
  rig.tick();
  nacks.clear();
  for (const auto& f : rig.received()) {
    Nack n;
    if (vf_test::payload_as(f, n)) nacks.push_back(n);
  }
  CHECK_TRUE(nacks.size() >= 2);
  CHECK_EQUAL(static_cast<unsigned>(NackReason::TaskInvalid), nacks[0].reason);
  CHECK_EQUAL(1U, nacks[0].detail);  // vertex 1 repeats vertex 0
  CHECK_EQUAL(static_cast<unsigned>(NackReason::NoTask), nacks.back().reason);
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Idle);
}

TEST(RuntimeLoop, testThatAFaultLatchesStopsTheMotorsAndIsReported) {
  RuntimeRig rig;
  start_on_curve(rig, 50000, 0);
  set_force(rig, 1.0, 0, 0);
  rig.tick(3);
  CHECK_TRUE(rig.motors.enabled());
  (void)rig.received();
  rig.force.set_status(vf::hal::kForceSaturated);
  rig.tick();
  const auto& s = rig.runtime.controller().state();
  CHECK_TRUE(s.run_state == RunState::Fault);
  CHECK_FALSE(rig.motors.enabled());
  CHECK_TRUE(rig.motors.brake());
  CHECK_EQUAL(0.0F, rig.motors.duty(0));
  auto frames = rig.received();
  FaultReport fr;
  CHECK_TRUE(vf_test::payload_as(frames.front(), fr));
  CHECK_EQUAL(1U, fr.code);  // force-saturated
  CHECK_EQUAL(s.tick, fr.tick);
  // The cause goes away: still latched. Start is refused until ClearFault.
  rig.force.set_status(vf::hal::kForceOk);
  rig.send(command(CommandCode::Start));
  rig.tick(10);
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Fault);
  frames = rig.received();
  Nack n;
  bool refused = false;
  for (const auto& f : frames) refused = refused || (vf_test::payload_as(f, n) && n.reason == static_cast<std::uint8_t>(NackReason::Faulted));
  CHECK_TRUE(refused);
  rig.send(command(CommandCode::ClearFault));
  rig.send(command(CommandCode::Start));
  rig.tick(6);
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Running);
}

TEST(RuntimeLoop, testThatAWatchdogResetIsReportedAtStart) {
  RuntimeRig rig(true);
  CHECK_TRUE(rig.runtime.configure(loop_config()).ok());
  rig.tick();
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Fault);
  CHECK_EQUAL(vf::runtime::kFaultWatchdogReset, rig.runtime.controller().state().faults);
  CHECK_EQUAL(1U, rig.watchdog.kicks());
}

TEST(RuntimeLoop, testThatAControlTickOfTheWholeLoopDoesNotAllocate) {
  RuntimeRig rig;
  CHECK_TRUE(rig.runtime.configure(loop_config()).ok());
  rig.set_position_counts(0, 35000, 0);
  set_bias_only(rig);
  std::vector<Vec3> sine;
  for (int i = 0; i < 1024; ++i) {
    const float x = 0.07F * static_cast<float>(i) / 1023.0F;
    sine.emplace_back(x, 0.035F * std::sin(6.2831853F * x / 0.07F), 0);
  }
  upload(rig, curve_segment(), sine);
  rig.send(command(CommandCode::Start));
  rig.serial.set_max_read(64);
  rig.tick(400);  // upload (about 13 kB at 64 bytes per tick), tare, start
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Running);
  set_force(rig, 1.0, 0.3, 0.1);
  // Queue measurements and parameter sets that arrive during the counted ticks.
  for (int i = 0; i < 50; ++i) {
    TrackerMeasurement m;
    m.sequence = static_cast<std::uint32_t>(i);
    m.point[0] = 0.001F * static_cast<float>(i);
    m.tangent[0] = 1;
    rig.send(m);
    rig.send(params({param(ParamId::CTau, 0.2F + 0.01F * static_cast<float>(i % 5)),
                     param(ParamId::KD, 250.0F + static_cast<float>(i % 3))}));  // k_d ramps rebuild the fixture
  }
  const std::size_t queued = rig.serial.rx_pending();
  vf_test::AllocationCounter allocations;
  for (int k = 0; k < 2000; ++k) {
    rig.tick();
    rig.encoders.advance(0, 5);
    if (rig.serial.tx_size() > vf_test::FakeSerialPort::kTxCapacity / 2) rig.serial.clear_tx();
  }
  CHECK_EQUAL(0U, allocations.count());
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Running);
  // The queued frames were all handled inside the counted ticks.
  CHECK_TRUE(queued > 3000);
  CHECK_EQUAL(0U, rig.serial.rx_pending());
  CHECK_EQUAL(251.0F, rig.runtime.controller().fixture_config().k_d);  // the last k_d, 250 + 49 % 3
}

TEST(RuntimeLoop, testThatA16BitEncoderWrapsWhileRunningWithoutAJump) {
  RuntimeRig rig(false, 16);
  vf::runtime::ControllerConfig c = loop_config();
  for (auto& a : c.sensing.axis) a.counts_per_m = 1e7F;  // 0.1 um per count: 6.5 mm per wrap
  CHECK_TRUE(rig.runtime.configure(c).ok());
  rig.encoders.set_count(0, 65000);  // near the top of the counter
  set_bias_only(rig);
  rig.send(command(CommandCode::Start));
  rig.tick(5);
  CHECK_TRUE(rig.runtime.controller().state().run_state == RunState::Running);
  const Real x0 = rig.runtime.controller().state().sensed.x_m.x();
  for (int k = 0; k < 200; ++k) {
    rig.encoders.advance(0, 50);  // 5 um per tick = 5 mm/s, through the wrap at tick 11
    rig.tick();
  }
  const auto& s = rig.runtime.controller().state();
  CHECK_TRUE(s.run_state == RunState::Running);
  CHECK_EQUAL(0U, s.faults);
  DOUBLES_EQUAL(0.001, static_cast<double>(s.sensed.x_m.x() - x0), 1e-7);
  DOUBLES_EQUAL(0.005, static_cast<double>(s.sensed.v_mps.x()), 1e-5);
}

TEST(RuntimeLoop, testThatTheLinkCountsHostSequenceNumbersAcrossTheWrap) {
  RuntimeRig rig;
  CHECK_TRUE(rig.runtime.configure(loop_config()).ok());
  rig.host_sequence = 65530;
  for (int i = 0; i < 12; ++i) rig.send(command(CommandCode::Stop));
  rig.host_sequence = 10;  // 6 .. 9 never sent: a gap of 4 after the wrap
  rig.send(command(CommandCode::Stop));
  rig.tick();
  const SequenceCounters& c = rig.runtime.link().sequence_counters();
  CHECK_EQUAL(13U, c.received);
  CHECK_EQUAL(4U, c.lost);
  CHECK_EQUAL(1U, c.gaps);
  CHECK_EQUAL(0U, c.duplicates + c.reordered);
  // Every one was answered, under its own number.
  std::size_t acks = 0;
  for (const auto& f : rig.received()) {
    Ack a;
    if (vf_test::payload_as(f, a) && a.acked_id == static_cast<std::uint8_t>(MessageId::Command)) ++acks;
  }
  CHECK_EQUAL(13U, acks);
}

// The Telemetry frames whose snapshot tick is in (after, up_to].
std::size_t telemetry_between(const std::vector<vf_test::DecodedFrame>& frames, std::uint32_t after,
                              std::uint32_t up_to) {
  std::size_t n = 0;
  for (const auto& f : frames) {
    Telemetry t;
    if (vf_test::payload_as(f, t) && t.tick > after && t.tick <= up_to) ++n;
  }
  return n;
}

constexpr int kTelemetryLatencyTicks = static_cast<int>(vf::runtime::HostLink::kTelemetryLatencyTicks);

TEST(RuntimeLoop, testThatTelemetryIsDecimated) {
  RuntimeRig rig;
  vf::runtime::ControllerConfig c = loop_config();
  c.telemetry_decimation = 10;
  CHECK_TRUE(rig.runtime.configure(c).ok());
  const std::uint32_t t0 = rig.runtime.controller().state().tick;
  // 100 ticks' snapshots, and the ticks that complete the last one.
  rig.tick(100 + kTelemetryLatencyTicks);
  CHECK_EQUAL(10U, telemetry_between(rig.received(), t0, t0 + 100));
  rig.send(params({param(ParamId::TelemetryDecimation, 4)}));
  const std::uint32_t t1 = rig.runtime.controller().state().tick;
  rig.tick(100 + kTelemetryLatencyTicks);
  CHECK_EQUAL(25U, telemetry_between(rig.received(), t1, t1 + 100));
}

// No tick pays for a whole telemetry frame, and none sends part of one: at
// the default decimation the frame snapped at tick t is on the wire at the
// end of tick t + kTelemetryLatencyTicks, not before, and after every tick
// the port has only whole frames. A reply produced meanwhile waits behind the
// frame, in sequence order.
TEST(RuntimeLoop, testThatTelemetryIsSpreadOverTicksAndSentOnlyWhole) {
  RuntimeRig rig;
  vf::runtime::ControllerConfig c = loop_config();
  c.telemetry_decimation = 20;
  CHECK_TRUE(rig.runtime.configure(c).ok());
  (void)rig.received();
  std::size_t telemetry = 0;
  std::size_t acks = 0;
  vf::protocol::SequenceTracker order;
  for (int k = 0; k < 200; ++k) {
    // Answered while a frame is being built (snapped at k = 19, 39, ...).
    if (k > 20 && k % 20 == 1) rig.send(command(CommandCode::Stop));
    rig.tick();
    const std::size_t size = rig.serial.tx_size();
    CHECK_TRUE_TEXT(size == 0 || rig.serial.tx()[size - 1] == 0x00, "the port got part of a frame");
    const auto frames = rig.received();
    CHECK_EQUAL(0U, rig.host_decoder.counters().dropped());
    const std::uint32_t now = rig.runtime.controller().state().tick;
    // The tick that handled the request skipped its share of the frame.
    const std::uint32_t latency = static_cast<std::uint32_t>(kTelemetryLatencyTicks) + (frames.size() > 1 ? 1U : 0U);
    for (const auto& f : frames) {
      CHECK_TRUE(order.observe(f.sequence) != vf::protocol::SequenceEvent::Reordered);
      Telemetry t;
      if (vf_test::payload_as(f, t)) {
        ++telemetry;
        CHECK_EQUAL(now - latency, t.tick);
      }
      if (f.id == static_cast<std::uint8_t>(MessageId::Ack)) {
        ++acks;
        CHECK_EQUAL(2U, frames.size());  // held back, it goes out with the telemetry frame, after it
        CHECK_EQUAL(static_cast<std::uint8_t>(MessageId::Telemetry), frames.front().id);
      }
    }
  }
  CHECK_EQUAL(9U, telemetry);  // the tenth, snapped at k = 199, is still being built
  CHECK_EQUAL(9U, acks);
  CHECK_EQUAL(0U, order.counters().gaps + order.counters().duplicates);
}

TEST(RuntimeLoop, testThatTheControlRateIsConfigurableFrom100HzTo10kHz) {
  for (const Real rate : {100.0F, 1000.0F, 10000.0F}) {
    RuntimeRig rig;
    vf::runtime::ControllerConfig c = loop_config();
    c.rate_hz = rate;
    // A force step gives a velocity step of 10 mm/s in one tick: 100 m/s^2
    // at 10 kHz, beyond the supervisor's default limit (which is right to
    // stop it; here the servo's arithmetic is under test).
    c.safety.max_acceleration_mps2 = 1000;
    CHECK_TRUE(rig.runtime.configure(c).ok());
    rig.period_us = static_cast<std::uint64_t>(1e6F / rate);
    rig.set_position_counts(50000, 0, 0);
    set_bias_only(rig);
    upload(rig, curve_segment(), {Vec3(0, 0, 0), Vec3(0.1F, 0, 0)});
    rig.send(command(CommandCode::Start));
    rig.tick(5);
    set_force(rig, 2.0, 0, 0);
    rig.tick();
    // The set-point advances by v T: the first duty is (k_p v T + k_v v) / N.
    const double v = 0.01;
    const double u = kKp * v / static_cast<double>(rate) + kKv * v;
    DOUBLES_EQUAL(u / kNewtonsPerDuty, static_cast<double>(rig.motors.duty(0)), 1e-6);
  }
  for (const Real bad : {50.0F, 20000.0F}) {
    vf::runtime::ControllerConfig c = loop_config();
    c.rate_hz = bad;
    STRCMP_EQUAL("rate_hz", vf::runtime::check(c).field);
  }
}

TEST(RuntimeLoop, testThatASlowOrStalledLinkNeverSendsPartOfAFrame) {
  RuntimeRig rig;
  vf::runtime::ControllerConfig c = loop_config();
  c.telemetry_decimation = 2;
  CHECK_TRUE(rig.runtime.configure(c).ok());
  // 50 bytes per tick take Telemetry (about 140 bytes) every other tick:
  // more than the link carries, so the queue fills and whole frames drop.
  rig.serial.set_max_write(50);
  rig.tick(200);
  // Stalled completely for a while.
  rig.serial.set_max_write(0);
  rig.tick(100);
  rig.serial.set_max_write(vf_test::FakeSerialPort::kTxCapacity);
  rig.tick(20);
  const auto frames = rig.received();
  CHECK_TRUE(frames.size() > 50);
  CHECK_EQUAL(0U, rig.host_decoder.counters().dropped());  // every frame arrived whole
  CHECK_TRUE(rig.runtime.link().counters().tx_dropped > 0);
  // The frames that were sent are in order, and each dropped one is a gap.
  vf::protocol::SequenceTracker seq;
  for (const auto& f : frames) CHECK_TRUE(seq.observe(f.sequence) != vf::protocol::SequenceEvent::Reordered);
  CHECK_EQUAL(0U, seq.counters().duplicates);
  CHECK_EQUAL(rig.runtime.link().counters().tx_dropped, seq.counters().lost);
}
