// The world's models against analytic cases: the eq. (16) plant closed by a PD
// servo (step response), the exact mass-damper step, Coulomb friction,
// backlash, encoder quantisation, the force sensor's codes and calibration,
// the camera geometry, timing and message numbers, the operator's aim once
// the fixture finishes, and the statistics of Table II.
#include "vfsim/world/camera.hpp"
#include "vfsim/world/force_sensor.hpp"
#include "vfsim/world/human_operator.hpp"
#include "vfsim/world/robot.hpp"
#include "vfsim/world/stats.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <complex>
#include <vector>

using namespace vfsim::world;

namespace {

constexpr double kPi = 3.14159265358979323846;

AxisParams ideal_axis() {
  AxisParams a;
  a.coulomb_friction_N = 0;
  a.backlash_m = 0;
  a.peak_current_A = 1e6;  // no saturation
  return a;
}

// Velocity step response of eq. (16),
//   V(s)/F(s) = (s + (k_p + k_v s) c) / (m s^2 + (b + k_v) s + k_p),
// to f = F0 for t >= 0, by partial fractions (poles 0 and the two roots).
double eq16_step_velocity(double m, double b, double k_p, double k_v, double c, double f0, double t) {
  using C = std::complex<double>;
  const C disc = std::sqrt(C((b + k_v) * (b + k_v) - 4 * m * k_p, 0));
  const C p1 = (-(b + k_v) + disc) / (2 * m);
  const C p2 = (-(b + k_v) - disc) / (2 * m);
  auto numerator = [&](C s) { return s * (1 + k_v * c) + k_p * c; };
  // V(s) = F0 N(s) / (s m (s - p1)(s - p2)).
  const C r0 = numerator(0) / (m * p1 * p2);
  const C r1 = numerator(p1) / (m * p1 * (p1 - p2));
  const C r2 = numerator(p2) / (m * p2 * (p2 - p1));
  return f0 * (r0 + r1 * std::exp(p1 * t) + r2 * std::exp(p2 * t)).real();
}

}  // namespace

TEST_GROUP(WorldRobot){};

TEST(WorldRobot, testThatTheStepResponseOfEq16MatchesItsClosedForm) {
  // Fixture: one ideal axis; a PD servo with velocity feed-forward on the
  // set-point integrated from v_d = c f, run fine enough to be continuous.
  const AxisParams p = ideal_axis();
  Axis axis(p, 0.0);
  const double k_p = 2.0e5, k_v = 1500, c = 0.004, f0 = 2.0, dt = 1e-6;
  double x_d = 0;
  // Test
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double t = i * dt;
    const double v_d = c * f0;
    const double u = k_p * (x_d - axis.position_m()) + k_v * (v_d - axis.velocity_m_per_s());
    axis.step(u / p.peak_force_N(), f0, dt);  // the human force also acts on the mass
    x_d += v_d * dt;
    if (i % 1000 == 999) {
      const double expected = eq16_step_velocity(p.mass_kg, p.damping_N_s_per_m, k_p, k_v, c, f0, t + dt);
      worst = std::max(worst, std::fabs(axis.velocity_m_per_s() - expected));
    }
  }
  // Assert: within 0.5 % of the final velocity c f0 everywhere, and settled to it.
  CHECK(worst < 0.005 * c * f0);
  DOUBLES_EQUAL(c * f0, axis.velocity_m_per_s(), 1e-4 * c * f0);
}

TEST(WorldRobot, testThatTheMassDamperStepIsExactForAHeldForce) {
  AxisParams p = ideal_axis();
  Axis axis(p, 0.0);
  const double f = 3.0, dt = 0.01;
  for (int i = 0; i < 50; ++i) axis.step(0.0, f, dt);
  const double t = 0.5, a = p.damping_N_s_per_m / p.mass_kg, v_inf = f / p.damping_N_s_per_m;
  DOUBLES_EQUAL(v_inf * (1 - std::exp(-a * t)), axis.velocity_m_per_s(), 1e-12);
  DOUBLES_EQUAL(v_inf * t - v_inf * (1 - std::exp(-a * t)) / a, axis.position_m(), 1e-12);
}

TEST(WorldRobot, testThatCoulombFrictionHoldsTheAxisBelowBreakaway) {
  AxisParams p = ideal_axis();
  p.coulomb_friction_N = 2.0;
  Axis axis(p, 0.0);
  for (int i = 0; i < 1000; ++i) axis.step(0.0, 1.9, 1e-3);
  DOUBLES_EQUAL(0.0, axis.position_m(), 0.0);
  for (int i = 0; i < 1000; ++i) axis.step(0.0, 2.5, 1e-3);
  CHECK(axis.velocity_m_per_s() > 0);
  // Released, it stops (and stays stopped) instead of reversing.
  for (int i = 0; i < 2000; ++i) axis.step(0.0, 0.0, 1e-3);
  DOUBLES_EQUAL(0.0, axis.velocity_m_per_s(), 0.0);
}

TEST(WorldRobot, testThatStaticFrictionHoldsAboveCoulombUntilBreakawayThenSlidesAgainstCoulomb) {
  AxisParams p = ideal_axis();
  p.coulomb_friction_N = 0.5;
  p.static_friction_N = 2.0;
  Axis axis(p, 0.0);
  for (int i = 0; i < 1000; ++i) axis.step(0.0, 1.9, 1e-3);  // above Coulomb, below breakaway
  DOUBLES_EQUAL(0.0, axis.position_m(), 0.0);
  axis.step(0.0, 2.1, 1e-3);  // breaks away
  CHECK(axis.velocity_m_per_s() > 0);
  // Sliding, 1.9 N keeps it moving: toward (1.9 - 0.5) / b, the kinetic level.
  for (int i = 0; i < 3000; ++i) axis.step(0.0, 1.9, 1e-3);
  DOUBLES_EQUAL((1.9 - 0.5) / p.damping_N_s_per_m, axis.velocity_m_per_s(), 1e-6);
}

TEST(WorldRobot, testThatBacklashLetsTheCarriageLagByHalfThePlayAfterAReversal) {
  AxisParams p = ideal_axis();
  p.backlash_m = 4e-6;
  Axis axis(p, 0.0);
  for (int i = 0; i < 500; ++i) axis.step(0.0, 1.0, 1e-3);  // forward
  DOUBLES_EQUAL(axis.position_m() - 2e-6, axis.carriage_position_m(), 1e-12);
  for (int i = 0; i < 3000; ++i) axis.step(0.0, -1.0, 1e-3);  // back past the start
  DOUBLES_EQUAL(axis.position_m() + 2e-6, axis.carriage_position_m(), 1e-12);
}

TEST(WorldRobot, testThatEncoderCountsQuantiseToTheResolution) {
  AxisParams p = ideal_axis();
  p.encoder_counts_per_m = 2e6;  // 0.5 um per count
  for (double x : {0.0, 1.26e-6, -1.26e-6, 0.0349999, -0.035, 4.9e-7, -1e-9}) {
    Axis axis(p, x);
    const std::int64_t n = axis.encoder_count();
    // A quadrature counter truncates toward minus infinity: n <= x/q < n + 1.
    CHECK(static_cast<double>(n) * 0.5e-6 <= x + 1e-15);
    CHECK(x < static_cast<double>(n + 1) * 0.5e-6);
  }
  Axis a(p, 1.26e-6);
  LONGS_EQUAL(2, a.encoder_count());
  Axis b(p, -1.26e-6);
  LONGS_EQUAL(-3, b.encoder_count());
}

TEST(WorldRobot, testThatTheMotorSaturatesAtFullDuty) {
  AxisParams p = ideal_axis();
  p.peak_current_A = 1.0;
  Axis axis(p, 0.0);
  axis.step(3.0, 0.0, 1e-3);
  CHECK(axis.saturated());
  DOUBLES_EQUAL(p.peak_force_N(), axis.motor_force_N(), 1e-12);
  DOUBLES_EQUAL(2 * kPi * 0.9 * 0.05 * 1.0 / 0.002, p.peak_force_N(), 1e-9);
}

TEST(WorldRobot, testThatTheToolTipFlexesWithTheHandleForce) {
  RobotParams rp;
  rp.axes = {ideal_axis(), ideal_axis(), ideal_axis()};
  rp.compliance_m_per_N = 1e-5;
  Robot robot(rp);
  const std::array<double, 3> hold{0, 0, 0};
  // Held by huge damping the carriage barely moves; the tip deflects by C f.
  for (int i = 0; i < 200; ++i) robot.step(hold, Vec3d(0.5, 0, 0), 1e-3);
  DOUBLES_EQUAL(robot.carriage_position_m().x() + 5e-6, robot.tool_tip_m().x(), 1e-8);
}

TEST_GROUP(WorldSensors){};

TEST(WorldSensors, testThatTheCalibrationMatrixMapsCodesBackToTheForce) {
  ForceSensorParams p;
  p.noise_rms_counts = 0;
  p.bias_rms_counts = 0;
  p.bias_drift_counts_per_sqrt_s = 0;
  p.mount_rotation_deg = 30;
  ForceSensor sensor(p, 7);
  for (const Vec3d& f : {Vec3d(1.0, -2.0, 0.3), Vec3d(-0.05, 0.0125, 0), Vec3d(10, 5, -3)}) {
    const ForceSample s = sensor.sample(f, 1e-3);
    CHECK_FALSE(s.saturated);
    const Vec3d back = sensor.decode_force_base(s.codes);
    // Six rounded channels, orthonormal mixing: within a few resolution steps.
    CHECK((back - f).norm() < 2.5 * p.force_resolution_N);
  }
}

TEST(WorldSensors, testThatTheForceSensorSaturatesAndSaysSo) {
  ForceSensorParams p;
  ForceSensor sensor(p, 1);
  const ForceSample s = sensor.sample(Vec3d(100, 0, 0), 1e-3);
  CHECK(s.saturated);
  for (std::int32_t c : s.codes) CHECK(c >= 0 && c <= sensor.max_code());
}

TEST(WorldSensors, testThatTheForceNoiseHasItsRms) {
  ForceSensorParams p;
  p.noise_rms_counts = 2.0;
  p.bias_drift_counts_per_sqrt_s = 0;
  ForceSensor sensor(p, 3);
  const int n = 20000;
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(sensor.decode_force_base(sensor.sample(Vec3d::Zero(), 1e-3).codes).x());
  // One channel's noise spreads over the axes; per axis it keeps its rms.
  DOUBLES_EQUAL(2.0 * p.force_resolution_N, sample_sd(x), 0.1 * 2.0 * p.force_resolution_N);
}

TEST(WorldSensors, testThatTheCameraMapsBasePointsToRotatedPixels) {
  CameraParams p;
  p.pixel_footprint_m = 0.05e-3;
  p.rotation_deg = 30;
  Camera cam(p, 1);
  const Vec2d tip(0.01, 0.02);
  // A point one footprint along base x appears rotated by -30 degrees in the image.
  const Vec2d px = cam.to_image_px(tip + Vec2d(p.pixel_footprint_m, 0), tip);
  DOUBLES_EQUAL(std::cos(kPi / 6), px.x(), 1e-9);
  DOUBLES_EQUAL(-std::sin(kPi / 6), px.y(), 1e-9);
  // The tool tip is at the mark, and the inverse gives back the base offset.
  CHECK(cam.to_image_px(tip, tip).norm() < 1e-12);
  const Vec2d q(0.003, -0.0042);
  CHECK((cam.offset_from_image(cam.to_image_px(tip + q, tip)) - q).norm() < 1e-15);
  // The field of view: 640 x 480 pixels.
  CHECK(cam.in_view(Vec2d(319, 239)));
  CHECK_FALSE(cam.in_view(Vec2d(321, 0)));
}

TEST(WorldSensors, testThatFramesArriveAtTheFrameRateAfterTheLatency) {
  CameraParams p;
  p.frame_rate_hz = 30;
  p.latency_s = 0.06;
  p.point_noise_px = 0;
  p.tangent_noise_rad = 0;
  Camera cam(p, 5);
  const Curve path = Curve::line(Vec2d(-0.1, 0.001), Vec2d(0.1, 0.001));
  int frames = 0;
  for (int k = 0; k < 2000; ++k) {
    ImageMeasurement m;
    const double t = k * 1e-3;
    if (cam.update(t, Vec3d::Zero(), path, 0.0, &m)) {
      ++frames;
      CHECK(t - m.capture_time_s >= 0.06 - 1e-12);
      CHECK(t - m.capture_time_s < 0.06 + 1e-3);
      // The line is 1 mm above the tip: 1 / 0.066 px, straight up in the image.
      DOUBLES_EQUAL(1e-3 / p.pixel_footprint_m, m.point_px.y(), 1e-9);
      DOUBLES_EQUAL(0.0, m.point_px.x(), 1e-9);
      DOUBLES_EQUAL(1.0, m.tangent.x(), 1e-12);
    }
  }
  CHECK(frames >= 57 && frames <= 59);  // 2 s at 30 Hz, less the latency
}

TEST(WorldSensors, testThatTheTrackerMeasuresTheTubeHalfWidthFromBothEdges) {
  CameraParams p;
  p.point_noise_px = 0;
  p.edge_noise_px = 0;
  Camera cam(p, 2);
  const Curve path = Curve::line(Vec2d(-0.1, 0), Vec2d(0.1, 0));
  ImageMeasurement m;
  for (int k = 0; k < 200; ++k)
    if (cam.update(k * 1e-3, Vec3d(0, 0.0005, 0), path, 0.0034, &m)) break;
  CHECK(m.has_width);
  DOUBLES_EQUAL(1.7e-3 / p.pixel_footprint_m, m.half_width_px, 1e-9);
  DOUBLES_EQUAL(-0.5e-3 / p.pixel_footprint_m, m.point_px.y(), 1e-9);
}

TEST(WorldSensors, testThatDropoutsLoseFrames) {
  CameraParams p;
  p.dropout_probability = 0.5;
  Camera cam(p, 9);
  const Curve path = Curve::line(Vec2d(-0.1, 0), Vec2d(0.1, 0));
  ImageMeasurement m;
  int arrived = 0;
  for (int k = 0; k < 10000; ++k) arrived += cam.update(k * 1e-3, Vec3d::Zero(), path, 0.0, &m) ? 1 : 0;
  CHECK(cam.frames_dropped() > 100 && cam.frames_dropped() < 200);
  CHECK(arrived + static_cast<int>(cam.frames_dropped()) >= 298);
}

TEST(WorldSensors, testThatAFrameWithoutThePathLeavesNoGapInTheMessageNumbers) {
  // The tip walks off a short line and back: frames that do not see the path
  // send no message, so the next message follows the last one; the frame
  // index still counts every capture.
  CameraParams p;
  Camera cam(p, 3);
  const Curve path = Curve::line(Vec2d(-0.002, 0), Vec2d(0.002, 0));
  std::uint32_t last_sequence = 0, hidden = 0;
  bool have_last = false;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    const double y = (k >= 1000 && k < 2000) ? 0.05 : 0.0;  // 50 mm away: out of view
    ImageMeasurement m;
    if (!cam.update(t, Vec3d(0, y, 0), path, 0.0, &m)) continue;
    if (!m.path_visible) {
      ++hidden;
      continue;
    }
    if (have_last) CHECK_EQUAL(last_sequence + 1, m.sequence);
    last_sequence = m.sequence;
    have_last = true;
  }
  CHECK(hidden > 20);
  CHECK(have_last);
}

namespace {

// The learned law of Table VI's controller (c = 1, eq. (31) with s1 = 0.0008,
// s2 = 3 s/m, kappa = 2 mm/s, v_max = 10 mm/s).
LearnedGain table6_gain() {
  LearnedGain g;
  g.c = 1.0;
  g.s1 = 0.0008;
  g.s2 = 3.0;
  g.kappa = 0.002;
  g.v_max = 0.010;
  return g;
}

// A person without spread, tremor, drift or probing: the tests below see the
// model's decisions alone.
OperatorParams quiet_person() {
  OperatorParams p;
  p.subject_cv = 0;
  p.trial_cv = 0;
  p.tremor_rms_N = 0;
  p.drift_rms_N = 0;
  p.probe_force_N = 0;
  return p;
}

}  // namespace

TEST_GROUP(WorldOperator){};

TEST(WorldOperator, testThatOnceTheFixtureSwitchesThePersonAimsAtTheMarkNotRoundTheRoute) {
  // A hairpin route: along x to (20, 0) mm, across to (20, 4) mm and back to
  // the mark at (16, 4) mm. From (18, 0) mm the route leads on along +x; once
  // the fixture has switched to its finishing segment the person pushes
  // toward the mark (up and back, -x +y).
  const OperatorParams p = quiet_person();
  const LearnedGain g = table6_gain();
  const Curve route({Vec2d(0, 0), Vec2d(0.020, 0), Vec2d(0.020, 0.004), Vec2d(0.016, 0.004)});
  const Vec3d tip(0.018, 0, 0);
  HumanOperator following(p, g, route, RouteEnd::Stop, 1e-3, 1, 2);
  HumanOperator finishing(p, g, route, RouteEnd::Stop, 1e-3, 1, 2);
  finishing.set_fixture_finishing(true);
  Vec3d f_following = Vec3d::Zero(), f_finishing = Vec3d::Zero();
  for (int k = 0; k < 400; ++k) {
    f_following = following.force(k * 1e-3, tip);
    f_finishing = finishing.force(k * 1e-3, tip);
  }
  CHECK(f_following.x() > 0);
  const Vec3d to_mark(-0.002, 0.004, 0);
  CHECK(f_finishing.normalized().dot(to_mark.normalized()) > 0.99);
}

TEST(WorldOperator, testThatBelowThePushFloorThePersonMakesASubmovementSizedToTheDistanceSeen) {
  // Fixture: the last 80 um to a mark, 20 um off the line to it, on an ideal
  // admittance (the tool moves at the learned law's speed for the push, no
  // lag), for a person with a sharp eye (1 um). There the push wanted is
  // below the floor, where a steady push at the floor, stopped only once the
  // tool is seen on the mark, would run past it by the floor speed times the
  // delay not predicted (about 11 um here).
  OperatorParams p = quiet_person();
  p.visual_resolution_m = 1e-6;
  const LearnedGain g = table6_gain();
  const Vec2d mark(0.001, 0);
  const Vec2d start = mark + Vec2d(-80e-6, 20e-6);
  const double tick_s = 1e-3;
  HumanOperator person(p, g, Curve::line(Vec2d(0, 0), mark), RouteEnd::Stop, tick_s, 1, 2);
  person.set_fixture_finishing(true);
  Vec2d tip = start;
  int off_floor_pushes = 0, push_ticks = 0, pause_ticks = 0;
  bool pushed = false;
  for (int k = 0; k < 2000; ++k) {
    const Vec3d f = person.force(k * tick_s, Vec3d(tip.x(), tip.y(), 0));
    const double f_N = f.head<2>().norm();
    if (f_N > 0 && std::fabs(f_N - p.min_push_N) > 1e-9) ++off_floor_pushes;
    if (f_N > 0 && pause_ticks == 0) ++push_ticks;
    if (f_N > 0) pushed = true;
    if (f_N == 0 && pushed) ++pause_ticks;
    if (f_N > 0 && pause_ticks > 0) break;  // the next submovement
    if (f_N > 0) tip += tick_s * g.speed_for_force(f_N) * f.head<2>() / f_N;
  }
  // Test: one push at the floor, as long as the floor speed needs to cover
  // the distance seen, then a pause of at least the reaction delay; it ends
  // within the paper's 5 um of the mark.
  LONGS_EQUAL(0, off_floor_pushes);
  const double floor_speed = g.speed_for_force(p.min_push_N);
  DOUBLES_EQUAL((mark - start).norm() / floor_speed, push_ticks * tick_s, 0.01);
  CHECK(pause_ticks * tick_s >= p.reaction_delay_s);
  CHECK((tip - mark).norm() < 5e-6);
}

TEST(WorldOperator, testThatTheLearnedGainInvertsEq31And32) {
  const LearnedGain g = table6_gain();
  for (double v : {0.0001, 0.001, 0.004, 0.0099}) DOUBLES_EQUAL(v, g.speed_for_force(g.force_for_speed(v)), 1e-12);
  DOUBLES_EQUAL(0.010, g.speed_for_force(g.force_for_speed(0.02)), 1e-12);
}

TEST(WorldOperator, testThatTremorLiesInThePhysiologicalBand) {
  // Fixture: a person told to hold still on a point (no route to follow
  // beyond the start), with tremor only.
  OperatorParams p = quiet_person();
  p.tremor_rms_N = OperatorParams{}.tremor_rms_N;
  p.noise_floor_N = 1.0;
  p.noise_reference_force_N = 0.0;  // noise at its full rms whatever the force
  p.min_push_N = 0;                 // no search pushes
  LearnedGain g;
  HumanOperator person(p, g, Curve::line(Vec2d(0, 0), Vec2d(1e-9, 0)), RouteEnd::Stop, 1e-3, 1, 2);
  std::vector<double> fy;
  for (int k = 0; k < 8192; ++k) fy.push_back(person.force(k * 1e-3, Vec3d::Zero()).y());
  // Test: the power spectrum's peak (a plain DFT over 1-30 Hz).
  double best_hz = 0, best_power = 0;
  for (double hz = 1; hz <= 30; hz += 0.25) {
    std::complex<double> acc = 0;
    for (std::size_t k = 2000; k < fy.size(); ++k)
      acc += fy[k] * std::exp(std::complex<double>(0, -2 * kPi * hz * static_cast<double>(k) * 1e-3));
    if (std::norm(acc) > best_power) {
      best_power = std::norm(acc);
      best_hz = hz;
    }
  }
  CHECK(best_hz >= 8 && best_hz <= 12);
}

TEST_GROUP(WorldStats){};

TEST(WorldStats, testThatTheStudentTDistributionHasItsKnownQuantiles) {
  DOUBLES_EQUAL(0.975, student_t_cdf(2.144787, 14), 1e-5);
  DOUBLES_EQUAL(0.5, student_t_cdf(0, 14), 1e-12);
  DOUBLES_EQUAL(0.95, student_t_cdf(1.761310, 14), 1e-5);
  // Table II's first row: t = 1.978 on 14 dof is p = 0.034 one-sided (printed 0.035).
  DOUBLES_EQUAL(0.034, 1 - student_t_cdf(1.978, 14), 0.001);
}

TEST(WorldStats, testThatTheTwoSampleTestPoolsTheVariance) {
  const std::vector<double> a{5, 6, 7, 8}, b{1, 2, 3, 4};
  const TTest t = two_sample_t(a, b);
  DOUBLES_EQUAL(6, t.dof, 0);
  DOUBLES_EQUAL(4.0 / std::sqrt(5.0 / 3.0 * 0.5), t.t, 1e-12);
  CHECK(t.p_one_sided < 0.01);
}
