// Beyond the paper: latency compensation and curvature
// feed-forward, in isolation and in a closed loop.
#include "vf/admittance.hpp"
#include "vf/vision_prediction.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>

using vf::Real;
using vf::Vec3;

TEST_GROUP(VisionPrediction){};

TEST(VisionPrediction, testThatHistoryInterpolatesBetweenSamples) {
  vf::PositionHistory h(2000);
  for (std::uint64_t t = 0; t <= 100000; t += 1000) {
    h.push(t, Vec3(static_cast<Real>(t) * 1e-6F, 0, 0));
  }
  Vec3 x;
  CHECK_TRUE(h.at(51500, &x));
  DOUBLES_EQUAL(0.0515, static_cast<double>(x.x()), 1e-7);
  CHECK_TRUE(h.at(200000, &x));  // newer than the newest: the newest
  DOUBLES_EQUAL(0.1, static_cast<double>(x.x()), 1e-7);
  CHECK_TRUE(h.size() <= vf::PositionHistory::kCapacity);
}

TEST(VisionPrediction, testThatHistoryRefusesTimesOlderThanItHolds) {
  vf::PositionHistory h(1000);
  for (std::uint64_t t = 0; t < 1000000; t += 1000) h.push(t, Vec3::Zero());
  Vec3 x;
  CHECK_FALSE(h.at(1000, &x));  // 128 samples of 1 ms hold the last 127 ms only
  CHECK_TRUE(h.at(999000 - 100000, &x));
  h.push(5, Vec3::Zero());  // time went backwards: start over
  CHECK_EQUAL(1U, h.size());
}

// A camera on the tool measures the path relative to the image centre. With a
// known latency and the tool moving at constant velocity, the paper's scheme
// reports the error of `latency` ago; the compensated one reports the present.
TEST(VisionPrediction, testThatCompensationRemovesLagAtConstantVelocity) {
  const Vec3 v(0.010F, -0.004F, 0);  // 10 mm/s along the line, approaching it at 4 mm/s
  const Vec3 x0(0, 0.003F, 0);
  const std::uint64_t latency_us = 50000;
  vf::PositionHistory history;
  auto tool_at = [&](std::uint64_t t_us) { return Vec3(x0 + v * (static_cast<Real>(t_us) * 1e-6F)); };
  for (std::uint64_t t = 0; t <= 400000; t += 1000) history.push(t, tool_at(t));
  // The path is the x axis.
  const std::uint64_t now = 400000, capture = now - latency_us;
  const Vec3 x_capture = tool_at(capture);
  const Vec3 measured_offset(0, -x_capture.y(), 0);  // e at capture: toward the line
  const Vec3 x_now = tool_at(now);
  const Vec3 true_error(0, -x_now.y(), 0);

  // Paper: the measured offset is used as e.
  const Real paper_lag = (measured_offset - true_error).norm();
  // Compensated: where the tool was + what it saw = the path point; then predict.
  Vec3 x_then;
  CHECK_TRUE(history.at(capture, &x_then));
  vf::LocalPath local;
  local.point = x_then + measured_offset;
  local.tangent = Vec3(1, 0, 0);
  const vf::PredictedReference r = vf::predict_reference(local, x_now, 0.005F, 0);
  const Vec3 compensated_error = r.point - x_now;

  DOUBLES_EQUAL(0.004 * 0.05, static_cast<double>(paper_lag), 1e-7);  // |v_normal| x latency
  CHECK_TRUE((compensated_error - true_error).norm() < 1e-7F);
  DOUBLES_EQUAL(0.0005, static_cast<double>(r.shift_m), 1e-7);  // 10 mm/s x 50 ms along the path
  CHECK_FALSE(r.limited);
}

TEST(VisionPrediction, testThatPredictionNeverExtrapolatesBeyondItsBound) {
  vf::LocalPath local;
  local.tangent = Vec3(1, 0, 0);
  const vf::PredictedReference r = vf::predict_reference(local, Vec3(0.05F, 0.001F, 0), 0.002F, 0);
  CHECK_TRUE(r.limited);
  DOUBLES_EQUAL(0.002, static_cast<double>(r.shift_m), 1e-9);
  DOUBLES_EQUAL(0.002, static_cast<double>(r.point.x()), 1e-9);
}

TEST(VisionPrediction, testThatPredictionOnCircleFindsClosestPoint) {
  const Real R = 0.01F;
  vf::LocalPath local;  // circle of radius R about the origin, measured at (R, 0)
  local.point = Vec3(R, 0, 0);
  local.tangent = Vec3(0, 1, 0);
  local.curvature = Vec3(-1.0F / R, 0, 0);
  const Real angle = 0.1F;
  const Vec3 x_now = 1.02F * R * Vec3(std::cos(angle), std::sin(angle), 0);
  const vf::PredictedReference r = vf::predict_reference(local, x_now, 0.005F, 0);
  // Second-order local path: close to the true closest point R (cos, sin).
  const Vec3 truth = R * Vec3(std::cos(angle), std::sin(angle), 0);
  CHECK_TRUE((r.point - truth).norm() < 2e-6F);
  CHECK_TRUE(std::fabs(r.tangent.dot(Vec3(-std::sin(angle), std::cos(angle), 0)) - 1) < 1e-4F);
}

TEST(VisionPrediction, testThatCurvatureEstimateMatchesCircleRadius) {
  const Real R = 0.02F;
  vf::CurvatureEstimator est;
  for (int i = 0; i < 60; ++i) {
    const Real a = 0.01F * static_cast<Real>(i);
    est.update(R * Vec3(std::cos(a), std::sin(a), 0), Vec3(-std::sin(a), std::cos(a), 0));
  }
  const Real a = 0.59F;
  const Vec3 inward(-std::cos(a), -std::sin(a), 0);
  DOUBLES_EQUAL(1.0 / 0.02, static_cast<double>(est.curvature().norm()), 1.0);
  CHECK_TRUE(est.curvature().normalized().dot(inward) > 0.99F);
}

namespace {

// A hard fixture (c_tau = 0) following a circle of radius R at a constant
// push, with a camera on the tool (30 Hz, one frame of latency), latency
// compensation on, and a first-order lag of the stage (time constant tau):
// the mean radial error over the second lap.
double circle_error(Real lead_time_s) {
  const Real R = 0.010F, speed = 0.010F, k_d = 300.0F, tau = 0.02F, dt = 0.001F;
  vf::PositionHistory history;
  vf::CurvatureEstimator curvature;
  Vec3 x(R, 0, 0), v_actual(0, speed, 0);
  vf::LocalPath local;
  bool have = false;
  std::uint64_t next_frame_us = 0, pending_capture_us = 0;
  Vec3 pending_offset = Vec3::Zero(), pending_tangent = Vec3::Zero();
  bool pending = false;
  double sum = 0;
  int n = 0;
  const int ticks = static_cast<int>(2 * 2 * 3.14159265 * 0.010 / 0.010 / 0.001);
  for (int k = 0; k < ticks; ++k) {
    const std::uint64_t now = static_cast<std::uint64_t>(k) * 1000;
    history.push(now, x);
    // The camera grabs a frame every 33 ms and delivers it 33 ms later.
    if (pending && now >= pending_capture_us + 33000) {
      Vec3 x_then;
      if (history.at(pending_capture_us, &x_then)) {
        local.point = x_then + pending_offset;
        local.tangent = pending_tangent;
        curvature.update(local.point, local.tangent);
        local.curvature = curvature.curvature();
        have = true;
      }
      pending = false;
    }
    if (!pending && now >= next_frame_us) {
      const Vec3 radial = Vec3(x.x(), x.y(), 0).normalized();
      pending_offset = R * radial - x;
      pending_tangent = Vec3(-radial.y(), radial.x(), 0);
      pending_capture_us = now;
      pending = true;
      next_frame_us = now + 33000;
    }
    Vec3 v_cmd(0, speed, 0);
    if (have) {
      const vf::PredictedReference r = vf::predict_reference(local, x, 0.005F, speed * lead_time_s);
      const Vec3 e = r.point - x;
      const Vec3 delta = r.tangent + k_d * e;  // signum(f . delta_p) = +1: pushing forward
      v_cmd = speed * vf::unit_or_zero(delta);
    }
    v_actual += (dt / tau) * (v_cmd - v_actual);
    x += dt * v_actual;
    if (k > ticks / 2) {
      sum += std::fabs(static_cast<double>(x.norm() - R));
      ++n;
    }
  }
  return sum / n;
}

}  // namespace

TEST(VisionPrediction, testThatCurvatureFeedForwardReducesErrorOnCircle) {
  const double without = circle_error(0.0F);
  const double with = circle_error(0.02F);  // lead time = the stage's lag
  std::printf("circle mean radial error: %.2f um without, %.2f um with curvature feed-forward\n", without * 1e6, with * 1e6);
  // Without feed-forward the direction lags the turn by omega * tau, and the
  // error settles where k_d e balances it: about v tau / (R k_d) = 67 um.
  CHECK_TRUE(without > 30e-6);
  CHECK_TRUE(with < 0.5 * without);
}
