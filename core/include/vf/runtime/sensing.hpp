#pragma once
// Sensing: encoder counts -> joint (= Cartesian) positions and velocities,
// force ADC codes -> a tared, filtered wrench in the base frame.
#include "vf/hal/encoders.hpp"
#include "vf/hal/force_adc.hpp"
#include "vf/config_error.hpp"
#include "vf/runtime/low_pass.hpp"

namespace vf::runtime {

using hal::kAxisCount;
using hal::kMaxForceChannels;
using CalibrationMatrix = Eigen::Matrix<Real, 6, static_cast<int>(kMaxForceChannels)>;

struct EncoderAxis {
  Real counts_per_m = 1.0e6F;     // 1 um per count
  std::int8_t sign = 1;           // +1 or -1: the count direction against the base axis
  std::int64_t offset_counts = 0; // the (unwrapped) count at x = 0
};

struct SensingConfig {
  EncoderAxis axis[kAxisCount];
  std::uint8_t force_channels = 6;
  // ATI-style: wrench (Fx, Fy, Fz, Tx, Ty, Tz) in N and N m = C (codes - bias).
  // Columns beyond force_channels must be zero.
  CalibrationMatrix calibration = default_calibration();
  Mat3 sensor_to_base = Mat3::Identity();  // rotation R_bs: f_base = R_bs f_sensor
  Real force_cutoff_hz = 30;
  Real velocity_cutoff_hz = 50;
  std::uint16_t tare_samples = 100;        // averaged to estimate the bias

  // 1 mN per code on channel i -> wrench component i (a 6-channel sensor
  // that reports the wrench directly).
  static CalibrationMatrix default_calibration();
};

ConfigError check(const SensingConfig& c);

// Unwraps a 16- or 32-bit hardware counter into a 64-bit count.
class EncoderUnwrapper {
 public:
  // The first sample after reset() seeds the count with the raw value read
  // as a signed number of that width, so a counter that starts near zero
  // does not start near 2^bits.
  std::int64_t update(std::uint32_t raw, std::uint8_t bits);
  void reset() { seeded_ = false; }
  std::int64_t count() const { return count_; }

 private:
  bool seeded_ = false;
  std::uint32_t last_raw_ = 0;
  std::int64_t count_ = 0;
};

struct SensedState {
  Vec3 x_m = Vec3::Zero();        // joint position (Cartesian stage: base frame)
  Vec3 v_mps = Vec3::Zero();      // low-passed backward difference
  Vec3 f_raw_n = Vec3::Zero();    // tared force, base frame, unfiltered
  Vec3 f_n = Vec3::Zero();        // tared force, base frame, low-passed: the f of eq. (6)
  Vec3 torque_nm = Vec3::Zero();  // tared torque about the sensor origin, base axes, low-passed
  std::int64_t counts[kAxisCount] = {0, 0, 0};  // unwrapped
  std::uint8_t encoder_status = 0;
  std::uint8_t force_status = 0;
  bool taring = false;            // the force is held at zero while the bias is measured
};

class Sensing {
 public:
  ConfigError configure(const SensingConfig& config, Real period_s);
  // Forgets the encoder history and the filters (not the bias).
  void reset();
  // New filter corners, applied from the next sample without a reset (a
  // first-order filter's state is its output, so the change is bumpless).
  ConfigError set_cutoffs(Real force_cutoff_hz, Real velocity_cutoff_hz);
  // The torque rows of the wrench (SensedState::torque_nm), on by default.
  // Off, torque_nm stays 0 and the calibration's torque rows are not
  // multiplied: the force is the same to the bit.
  void set_torque_estimate(bool on) { torque_estimate_ = on; }
  bool torque_estimate() const { return torque_estimate_; }
  // Starts a tare: the next tare_samples force samples give the bias.
  void start_tare();
  bool taring() const { return tare_count_ < tare_target_; }

  const SensedState& update(const std::uint32_t (&counts)[kAxisCount], std::uint8_t counter_bits,
                            std::uint8_t encoder_status,
                            const std::int32_t (&codes)[kMaxForceChannels],
                            std::uint8_t force_status);
  // The same, written into `state` in place (every field, every call)
  // instead of into state().
  void update(const std::uint32_t (&counts)[kAxisCount], std::uint8_t counter_bits, std::uint8_t encoder_status,
              const std::int32_t (&codes)[kMaxForceChannels], std::uint8_t force_status, SensedState& state);
  // As of the last update() that wrote into the sensing's own state.
  const SensedState& state() const { return state_; }
  const SensingConfig& config() const { return config_; }
  Real bias(std::size_t channel) const { return bias_[channel]; }

 private:
  SensingConfig config_;
  Real period_s_ = 0.001F;
  Real inverse_period_ = 1000;
  Real metres_per_count_[kAxisCount] = {1e-6F, 1e-6F, 1e-6F};
  EncoderUnwrapper unwrap_[kAxisCount];
  bool have_previous_ = false;
  Vec3 previous_x_ = Vec3::Zero();
  LowPass3 velocity_filter_;
  LowPass3 force_filter_;
  LowPass3 torque_filter_;
  Real bias_[kMaxForceChannels] = {};
  std::int64_t tare_sum_[kMaxForceChannels] = {};
  std::uint32_t tare_count_ = 0;
  std::uint32_t tare_target_ = 0;
  bool torque_estimate_ = true;
  SensedState state_;
};

}  // namespace vf::runtime
