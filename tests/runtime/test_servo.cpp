// The joint servo of eq. (16): u = k_p (x_d - x) + k_v (v_d - x'), x_d the
// integral of v_d; duty = u / newtons_per_duty, saturated, with anti-windup,
// and bumpless gain changes.
#include "vf/runtime/servo.hpp"

#include <CppUTest/TestHarness.h>

using vf::Real;
using vf::Vec3;
using namespace vf::runtime;

TEST_GROUP(Servo){};

TEST(Servo, testThatPdOnIntegratedSetPointFollowsEq16) {
  ServoConfig c;
  c.gains.k_p = Vec3(1000, 2000, 3000);
  c.gains.k_v = Vec3(10, 20, 30);
  c.newtons_per_duty = Vec3::Constant(100);
  JointServo s;
  CHECK_TRUE(s.configure(c, 0.001F).ok());
  s.reset(Vec3::Zero());
  const Vec3 v_d(0.01F, -0.02F, 0);
  // The plant has not moved: x = 0, x' = 0.
  ServoOutput out = s.step(v_d, Vec3::Zero(), Vec3::Zero());
  // x_d = v_d T; u = k_p x_d + k_v v_d.
  DOUBLES_EQUAL(1e-5, static_cast<double>(out.x_d_m.x()), 1e-10);
  DOUBLES_EQUAL(1000 * 1e-5 + 10 * 0.01, static_cast<double>(out.u_n.x()), 1e-6);
  DOUBLES_EQUAL(2000 * -2e-5 + 20 * -0.02, static_cast<double>(out.u_n.y()), 1e-6);
  DOUBLES_EQUAL(static_cast<double>(out.u_n.x()) / 100, static_cast<double>(out.duty.x()), 1e-8);
  out = s.step(v_d, Vec3(5e-6F, 0, 0), Vec3(0.005F, 0, 0));
  DOUBLES_EQUAL(1000 * (2e-5 - 5e-6) + 10 * (0.01 - 0.005), static_cast<double>(out.u_n.x()), 1e-6);
}

TEST(Servo, testThatDutySaturatesAndSetPointDoesNotWindUp) {
  ServoConfig c;
  c.gains.k_p.setConstant(1000);
  c.gains.k_v.setConstant(0);
  c.newtons_per_duty.setConstant(1);  // 1 N at full duty: saturates at 1 mm error
  c.max_following_error_m = 0.05F;
  JointServo s;
  CHECK_TRUE(s.configure(c, 0.001F).ok());
  s.reset(Vec3::Zero());
  const Vec3 v_d(0.1F, 0, 0);  // 0.1 mm per tick while the axis is stuck at 0
  ServoOutput out;
  for (int k = 0; k < 100; ++k) out = s.step(v_d, Vec3::Zero(), Vec3::Zero());
  CHECK_EQUAL(1.0F, out.duty.x());
  CHECK_TRUE((out.saturated & 1U) != 0);
  // x_d stopped once the duty saturated: about 1 mm, far below 100 x 0.1 mm.
  CHECK_TRUE(out.x_d_m.x() <= 0.0011F);
  // When the command reverses, the duty leaves saturation at once.
  out = s.step(Vec3(-0.1F, 0, 0), Vec3::Zero(), Vec3::Zero());
  CHECK_TRUE(out.duty.x() < 1.0F);
}

// Saturation is symmetric: a duty past -duty_limit is clamped to exactly
// -duty_limit (here the damping term alone: the set-point does not move, so
// the anti-windup has nothing to hold).
TEST(Servo, testThatANegativeDutySaturatesAtMinusTheLimit) {
  ServoConfig c;
  c.gains.k_p.setConstant(1000);
  c.gains.k_v.setConstant(1);
  c.newtons_per_duty.setConstant(1);
  c.duty_limit = 0.5F;
  JointServo s;
  CHECK_TRUE(s.configure(c, 0.001F).ok());
  s.reset(Vec3::Zero());
  // At rest demanded, moving at +5 m/s: u = k_v (0 - 5) = -5 N, duty -5.
  const ServoOutput out = s.step(Vec3::Zero(), Vec3::Zero(), Vec3(5, 0, 0));
  CHECK_EQUAL(-0.5F, out.duty.x());
  CHECK_TRUE((out.saturated & 1U) != 0);
  CHECK_EQUAL(0.0F, out.duty.y());
}

TEST(Servo, testThatFollowingErrorIsClamped) {
  ServoConfig c;
  c.max_following_error_m = 0.001F;
  JointServo s;
  CHECK_TRUE(s.configure(c, 0.001F).ok());
  s.reset(Vec3::Zero());
  ServoOutput out;
  for (int k = 0; k < 1000; ++k) out = s.step(Vec3(0, 0, 1), Vec3::Zero(), Vec3::Zero());
  CHECK_TRUE(out.x_d_m.z() <= 0.001F);
}

TEST(Servo, testThatGainChangeIsBumpless) {
  ServoConfig c;
  JointServo s;
  CHECK_TRUE(s.configure(c, 0.001F).ok());
  s.reset(Vec3::Zero());
  const Vec3 v_d(0.002F, 0.001F, 0);
  ServoOutput before;
  for (int k = 0; k < 20; ++k) before = s.step(v_d, Vec3::Zero(), Vec3(0.0005F, 0, 0));
  ServoGains g;
  g.k_p = Vec3::Constant(8000);
  g.k_v = Vec3::Constant(5);
  CHECK_TRUE(s.set_gains(g).ok());
  // The same inputs once more, v_d = 0 so that x_d does not move: u has to
  // stay where it was (the set-point re-seeding absorbs the new gains).
  const ServoOutput after = s.step(Vec3::Zero(), Vec3::Zero(), Vec3(0.0005F, 0, 0));
  for (int i = 0; i < 3; ++i) {
    const double expected = static_cast<double>(before.u_n(i)) -
                            static_cast<double>(g.k_v(i)) * static_cast<double>(v_d(i));
    DOUBLES_EQUAL(expected, static_cast<double>(after.u_n(i)), 1e-4);
  }
  CHECK_FALSE(s.set_gains(ServoGains{Vec3::Zero(), Vec3::Zero()}).ok());
}
