// Sensing: encoder counts -> metres (counts per metre, sign, offset, 16- and
// 32-bit wrap), the velocity estimate, the 6 x N calibration matrix, tare,
// the sensor -> base rotation and the low-pass filter.
#include "vf/runtime/sensing.hpp"

#include "support/random.hpp"

#include <cstring>

#include <CppUTest/TestHarness.h>

#include <cmath>

using vf::Real;
using vf::Vec3;
using namespace vf::runtime;

namespace {

struct Samples {
  std::uint32_t counts[kAxisCount] = {0, 0, 0};
  std::int32_t codes[kMaxForceChannels] = {};
};

const SensedState& feed(Sensing& s, const Samples& in, std::uint8_t bits = 32) {
  return s.update(in.counts, bits, 0, in.codes, 0);
}

}  // namespace

TEST_GROUP(Sensing){};

TEST(Sensing, testThatSixteenBitCounterWrapsBothWays) {
  EncoderUnwrapper u;
  CHECK_EQUAL(65530, u.update(65530, 16) + 65536);  // seeded as a signed 16-bit value: -6
  CHECK_EQUAL(-6, u.count());
  CHECK_EQUAL(4, u.update(4, 16));                  // +10 across the wrap
  CHECK_EQUAL(-1, u.update(65535, 16));             // -5 back across it
  // Many turns forward in steps below half the range.
  std::uint32_t raw = 65535;
  std::int64_t expect = -1;
  for (int i = 0; i < 1000; ++i) {
    raw = (raw + 30000U) & 0xFFFFU;
    expect += 30000;
    CHECK_EQUAL(expect, u.update(raw, 16));
  }
}

TEST(Sensing, testThatThirtyTwoBitCounterWraps) {
  EncoderUnwrapper u;
  CHECK_EQUAL(-2, u.update(0xFFFFFFFEU, 32));
  CHECK_EQUAL(3, u.update(3, 32));
  CHECK_EQUAL(0x7FFFFFFFLL + 3, u.update(0x80000002U, 32));  // just under half the range ahead
}

TEST(Sensing, testThatCountsBecomeMetresWithSignAndOffset) {
  SensingConfig c;
  c.axis[0] = {2000.0F, 1, 100};     // 0.5 mm per count
  c.axis[1] = {1.0e6F, -1, 0};
  c.axis[2] = {4.0e5F, 1, -400};
  Sensing s;
  CHECK_TRUE(s.configure(c, 0.001F).ok());
  Samples in;
  in.counts[0] = 300;
  in.counts[1] = 250;
  in.counts[2] = 0;
  const SensedState& st = feed(s, in);
  DOUBLES_EQUAL(0.1, static_cast<double>(st.x_m.x()), 1e-7);
  DOUBLES_EQUAL(-250e-6, static_cast<double>(st.x_m.y()), 1e-10);
  DOUBLES_EQUAL(0.001, static_cast<double>(st.x_m.z()), 1e-9);
}

TEST(Sensing, testThatPositionIsContinuousAcrossA16BitWrap) {
  SensingConfig c;
  c.axis[0].counts_per_m = 1e5F;  // 10 um per count
  c.velocity_cutoff_hz = 1e6F;    // no filtering: the raw difference
  Sensing s;
  CHECK_TRUE(s.configure(c, 0.001F).ok());
  Samples in;
  in.counts[0] = 65500;
  Real last = feed(s, in, 16).x_m.x();
  for (int i = 0; i < 100; ++i) {
    in.counts[0] = (in.counts[0] + 7U) & 0xFFFFU;
    const SensedState& st = feed(s, in, 16);
    DOUBLES_EQUAL(7e-5, static_cast<double>(st.x_m.x() - last), 1e-9);
    DOUBLES_EQUAL(0.07, static_cast<double>(st.v_mps.x()), 1e-5);  // 7 counts per ms
    last = st.x_m.x();
  }
}

TEST(Sensing, testThatVelocityLowPassConvergesAtItsCorner) {
  SensingConfig c;
  c.axis[0].counts_per_m = 1e6F;
  c.velocity_cutoff_hz = 20;
  Sensing s;
  CHECK_TRUE(s.configure(c, 0.001F).ok());
  Samples in;
  (void)feed(s, in);
  const Real alpha = low_pass_alpha(20, 0.001F);
  // A constant 10 mm/s from rest: after k ticks v = 0.01 (1 - (1 - alpha)^k).
  Real v = 0;
  for (int k = 1; k <= 200; ++k) {
    in.counts[0] += 10;
    v = feed(s, in).v_mps.x();
    const double expect = 0.01 * (1 - std::pow(1.0 - static_cast<double>(alpha), k));
    DOUBLES_EQUAL(expect, static_cast<double>(v), 1e-5);
  }
  DOUBLES_EQUAL(0.01, static_cast<double>(v), 1e-5);
}

TEST(Sensing, testThatLowPassAlphaUsesOnlyArithmetic) {
  const Real a = low_pass_alpha(10, 0.001F);
  const Real wt = kTwoPi * 10 * 0.001F;
  CHECK_EQUAL(wt / (1 + wt), a);
  CHECK_EQUAL(1.0F, low_pass_alpha(600, 0.001F));  // above Nyquist: off
  CHECK_EQUAL(1.0F, low_pass_alpha(vf::kInfinity, 0.001F));
}

TEST(Sensing, testThatCalibrationMatrixTareAndRotationGiveTheBaseWrench) {
  SensingConfig c;
  c.force_channels = 7;
  c.force_cutoff_hz = 1e6F;  // no filtering, to check the matrix exactly
  c.tare_samples = 4;
  vf_test::Rng rng(21);
  c.calibration.setZero();
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 7; ++col) c.calibration(row, col) = rng.uniform(-0.01F, 0.01F);
  }
  // Sensor z along base x, sensor x along base y (a rotation, det +1).
  c.sensor_to_base << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  Sensing s;
  const vf::ConfigError e = s.configure(c, 0.001F);
  CHECK_TRUE_TEXT(e.ok(), e.field);
  const std::int32_t bias[7] = {1000, -2000, 300, 0, 45, -6, 7000};
  Samples in;
  s.start_tare();
  for (int k = 0; k < 4; ++k) {
    for (int i = 0; i < 7; ++i) in.codes[i] = bias[i] + (k % 2 == 0 ? 2 : -2);  // noise averages out
    const SensedState& st = feed(s, in);
    CHECK_TRUE(st.taring);
    CHECK_TRUE(st.f_n.isZero());
  }
  CHECK_FALSE(s.taring());
  for (int i = 0; i < 7; ++i) DOUBLES_EQUAL(bias[i], static_cast<double>(s.bias(i)), 1e-3);
  const std::int32_t load[7] = {120, -40, 0, 300, -7, 55, 1};
  for (int i = 0; i < 7; ++i) in.codes[i] = bias[i] + load[i];
  const SensedState& st = feed(s, in);
  Eigen::Matrix<Real, 8, 1> g = Eigen::Matrix<Real, 8, 1>::Zero();
  for (int i = 0; i < 7; ++i) g(i) = static_cast<Real>(load[i]);
  const Eigen::Matrix<Real, 6, 1> w = c.calibration * g;
  const Vec3 f_base = c.sensor_to_base * w.head<3>();
  const Vec3 t_base = c.sensor_to_base * w.tail<3>();
  for (int i = 0; i < 3; ++i) {
    DOUBLES_EQUAL(static_cast<double>(f_base(i)), static_cast<double>(st.f_n(i)), 1e-5);
    DOUBLES_EQUAL(static_cast<double>(t_base(i)), static_cast<double>(st.torque_nm(i)), 1e-5);
  }
  // Base x is sensor z.
  DOUBLES_EQUAL(static_cast<double>(w(2)), static_cast<double>(st.f_n.x()), 1e-5);
}

// Without the torque estimate the force is the same to the bit (each row of
// the calibration product is its own sum) and the torque stays 0, over
// random calibrations, biases and loads.
TEST(Sensing, testThatTheForceWithoutTheTorqueEstimateIsTheSameToTheBit) {
  vf_test::Rng rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    SensingConfig c;
    c.force_cutoff_hz = 30;
    c.tare_samples = 2;
    c.calibration.setZero();
    for (int row = 0; row < 6; ++row) {
      for (int col = 0; col < 6; ++col) c.calibration(row, col) = rng.uniform(-0.01F, 0.01F);
    }
    Sensing with_torque;
    Sensing without_torque;
    CHECK_TRUE(with_torque.configure(c, 0.001F).ok());
    CHECK_TRUE(without_torque.configure(c, 0.001F).ok());
    without_torque.set_torque_estimate(false);
    with_torque.start_tare();
    without_torque.start_tare();
    Samples in;
    for (int k = 0; k < 20; ++k) {
      for (int i = 0; i < 6; ++i) in.codes[i] = static_cast<std::int32_t>(rng.uniform(-5000.0F, 5000.0F));
      const SensedState a = feed(with_torque, in);
      const SensedState b = feed(without_torque, in);
      for (int i = 0; i < 3; ++i) {
        CHECK_EQUAL(0, std::memcmp(&a.f_n(i), &b.f_n(i), sizeof(Real)));
        CHECK_EQUAL(0, std::memcmp(&a.f_raw_n(i), &b.f_raw_n(i), sizeof(Real)));
      }
      CHECK_TRUE(b.torque_nm.isZero());
      if (k > 2) CHECK_FALSE(a.torque_nm.isZero());
    }
  }
}

TEST(Sensing, testThatTareOnCommandRemovesANewBias) {
  SensingConfig c;
  c.force_cutoff_hz = 1e6F;
  c.tare_samples = 10;
  Sensing s;
  CHECK_TRUE(s.configure(c, 0.001F).ok());
  Samples in;
  in.codes[2] = 500;  // 0.5 N on z with the default 1 mN/code matrix
  DOUBLES_EQUAL(0.5, static_cast<double>(feed(s, in).f_n.z()), 1e-6);
  s.start_tare();
  for (int k = 0; k < 10; ++k) (void)feed(s, in);
  DOUBLES_EQUAL(0.0, static_cast<double>(feed(s, in).f_n.z()), 1e-6);
  in.codes[2] = 1500;
  DOUBLES_EQUAL(1.0, static_cast<double>(feed(s, in).f_n.z()), 1e-6);
}

TEST(Sensing, testThatBadConfigurationNamesTheField) {
  SensingConfig c;
  c.axis[1].counts_per_m = 0;
  vf::ConfigError e = check(c);
  STRCMP_EQUAL("sensing.axis.counts_per_m", e.field);
  CHECK_EQUAL(1, e.index);
  c = SensingConfig();
  c.sensor_to_base(0, 0) = 2;
  STRCMP_EQUAL("sensing.sensor_to_base", check(c).field);
  c = SensingConfig();
  c.calibration(0, 7) = 1;  // a 6-channel sensor with a weight on channel 7
  e = check(c);
  STRCMP_EQUAL("sensing.calibration", e.field);
  CHECK_EQUAL(7, e.index);
}
