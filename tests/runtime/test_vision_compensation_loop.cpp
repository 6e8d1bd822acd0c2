// Issue 9 through the runtime Controller with fake devices: in the Paper
// vision mode, latency compensation moves a late measurement to the present
// (constant velocity, known latency), for a tracker that forms base-frame
// points with the tool position at capture and for one that uses the
// position at receipt (host_sim's); both schemes tick allocation-free.
#include "vf/runtime/controller.hpp"

#include "fakes/fake_encoders.hpp"
#include "fakes/fake_force_adc.hpp"
#include "fakes/fake_motor_pwm.hpp"
#include "support/allocation_counter.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using vf::Real;
using vf::Vec3;
using vf::runtime::RunState;

namespace {

constexpr double kSpeedMps = 0.010;         // 10 mm/s along +x
constexpr std::uint64_t kLatencyUs = 60000;  // two frames at 30 Hz
constexpr std::uint64_t kFrameUs = 33333;
constexpr std::uint64_t kPeriodUs = 1000;

struct Loop {
  explicit Loop(bool compensated, bool point_at_receipt) {
    vf::runtime::ControllerConfig c;
    c.rate_hz = 1000;
    c.sensing.tare_samples = 5;
    c.sensing.velocity_cutoff_hz = 1e6F;
    c.fixture.kind = vf::FixtureKind::Curve;
    c.vision_mode = vf::runtime::VisionMode::Paper;
    c.vision_timeout_s = 0.2F;
    c.vision_prediction.latency_compensation = compensated;
    c.vision_prediction.curvature_feed_forward = compensated;
    c.vision_prediction.point_uses_position_at_receipt = point_at_receipt;
    // The encoders are scripted, not driven: the servo's following error is
    // not what this test is about.
    c.servo.max_following_error_m = 1.0F;
    c.safety.following_error_limit_m = 1.0F;
    receipt_ = point_at_receipt;
    CHECK_TRUE(controller.configure(c).ok());
    CHECK_TRUE(controller.command(vf::runtime::RunCommand::Start).ok);
  }

  double x_at(std::uint64_t t_us) const { return kSpeedMps * static_cast<double>(t_us) * 1e-6; }

  // One tick at now_us: the tool at x(now) on the line y = 0; a frame
  // captured at capture_us arrives now when it is due.
  void tick() {
    now_us += kPeriodUs;
    const auto counts = static_cast<std::int32_t>(x_at(now_us) * 1e6 + 0.5);
    encoders.set_count(0, static_cast<std::uint32_t>(counts));
    if (now_us >= next_capture_us + kLatencyUs) {
      vf::VisionSample m;
      m.sequence = sequence++;
      m.capture_time_us = next_capture_us;
      m.frame = vf::SampleFrame::Base;
      // The path point under the tool at capture: offset 0 in the image.
      // A tracker that knows only the current position adds that instead.
      const double x_used = receipt_ ? x_at(now_us - kPeriodUs) : x_at(next_capture_us);
      m.point.x() = static_cast<float>(x_used);
      m.tangent.x() = 1.0F;
      CHECK_TRUE(controller.measurement(m, now_us).ok);
      next_capture_us += kFrameUs;
    }
    controller.tick(encoders, force, motors, now_us);
  }

  vf_test::FakeEncoders encoders{32};
  vf_test::FakeForceAdc force;
  vf_test::FakeMotorPwm motors;
  vf::PathBuffer<16> path;
  vf::ClosestPointTrackerBuffer<16> tracker;
  vf::runtime::Controller controller{path, tracker};
  std::uint64_t now_us = 100000;
  std::uint64_t next_capture_us = 100000;
  std::uint32_t sequence = 0;
  bool receipt_ = false;
};

// The largest along-path error |e_x| of eq. (12) over a second of running.
double max_lag_m(bool compensated, bool point_at_receipt) {
  Loop loop(compensated, point_at_receipt);
  for (int i = 0; i < 200; ++i) loop.tick();  // tare, first frames
  double worst = 0;
  for (int i = 0; i < 1000; ++i) {
    loop.tick();
    const vf::runtime::StateRecord& s = loop.controller.state();
    CHECK_TRUE(s.run_state == RunState::Running);
    CHECK_FALSE(s.reference.vision_stale);
    const double e = std::abs(static_cast<double>(s.fixture.error.x()));
    if (e > worst) worst = e;
  }
  return worst;
}

}  // namespace

TEST_GROUP(VisionCompensationLoop) {};

TEST(VisionCompensationLoop, testThatThePaperSchemeLagsByTheLatencyAndTheFrameInterval) {
  // Between frames the reference is the point under the tool when the frame
  // was captured: up to (latency + one frame) of motion behind.
  const double lag = max_lag_m(false, false);
  DOUBLES_EQUAL(kSpeedMps * (kLatencyUs + kFrameUs) * 1e-6, lag, 2e-5);
}

TEST(VisionCompensationLoop, testThatCompensationRemovesTheLagForATrackerReportingPointsAtCapture) {
  CHECK(max_lag_m(true, false) < 2e-6);  // the encoder quantum is 1 um
}

TEST(VisionCompensationLoop, testThatCompensationRemovesTheLagForATrackerAddingThePositionAtReceipt) {
  // Without compensation the point holds from one receipt to the next: up to
  // one frame of motion behind (the latency hides in the offset, which is
  // zero along a straight line).
  DOUBLES_EQUAL(kSpeedMps * kFrameUs * 1e-6, max_lag_m(false, true), 2e-5);
  CHECK(max_lag_m(true, true) < 2e-6);
}

TEST(VisionCompensationLoop, testThatBothSchemesTickWithoutAllocating) {
  for (const bool compensated : {false, true}) {
    Loop loop(compensated, true);
    for (int i = 0; i < 200; ++i) loop.tick();
    vf_test::AllocationCounter counter;
    for (int i = 0; i < 500; ++i) loop.tick();  // measurements arrive in between
    LONGS_EQUAL(0, counter.count());
  }
}

TEST(VisionCompensationLoop, testThatBadPredictionSettingsAreRefusedByName) {
  vf::PathBuffer<16> path;
  vf::ClosestPointTrackerBuffer<16> tracker;
  vf::runtime::Controller controller{path, tracker};
  vf::runtime::ControllerConfig c;
  c.vision_prediction.curvature_smoothing = 0;
  vf::ConfigError e = controller.configure(c);
  CHECK_FALSE(e.ok());
  STRCMP_EQUAL("vision_prediction.curvature_smoothing", e.field);
  c = vf::runtime::ControllerConfig();
  c.vision_prediction.max_shift_m = -1e-3F;
  e = controller.configure(c);
  STRCMP_EQUAL("vision_prediction.max_shift_m", e.field);
  c = vf::runtime::ControllerConfig();
  c.vision_prediction.lead_time_s = 2.0F;
  e = controller.configure(c);
  STRCMP_EQUAL("vision_prediction.lead_time_s", e.field);
}
