#pragma once
// The handle's force/torque sensor: a wrench in the base frame becomes raw
// ADC codes of six strain-gauge channels, with the sensor's resolution,
// noise, a drifting bias and saturation. The codes are what a firmware reads
// through ForceAdc; calibration_matrix() is the ATI-style 6 x N (here 6 x 6)
// matrix that maps bias-free codes back to the wrench in the sensor frame:
//   wrench_sensor = C (codes - zero_code)
// with forces in N and torques in N m (docs/world-models.md, "Force sensor").
#include "vfsim/world/curve.hpp"
#include "vfsim/world/random.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace vfsim::world {

using Mat6d = Eigen::Matrix<double, 6, 6>;
using Vec6d = Eigen::Matrix<double, 6, 1>;

constexpr std::size_t kForceChannels = 6;
using AdcCodes = std::array<std::int32_t, kForceChannels>;

struct ForceSensorParams {
  double force_resolution_N = 0.0125;      // III-A: "the force sensor resolution is 12.5 mN"
  double torque_resolution_N_m = 0.0005;
  int adc_bits = 12;                        // offset binary, zero at mid-scale
  double noise_rms_counts = 0.6;            // per channel, white
  double bias_rms_counts = 15.0;            // initial offset per channel (removed by tare)
  double bias_drift_counts_per_sqrt_s = 0.3;  // random walk of the offset
  double mount_rotation_deg = 0.0;          // sensor frame = Rz(angle)' * base frame
  Vec3d grip_offset_m = Vec3d(0, 0, 0.05);  // where the hand pushes, in the sensor frame
  double sample_rate_hz = 1000.0;
};

struct ForceSample {
  AdcCodes codes{};
  bool saturated = false;
};

class ForceSensor {
 public:
  ForceSensor(const ForceSensorParams& p, std::uint64_t seed);

  // One conversion of the handle force (base frame, N), after dt of drift.
  ForceSample sample(const Vec3d& force_base_N, double dt_s);

  std::int32_t zero_code() const { return 1 << (p_.adc_bits - 1); }
  std::int32_t max_code() const { return (1 << p_.adc_bits) - 1; }
  // wrench in the sensor frame (fx fy fz tx ty tz) = C (codes - zero_code).
  const Mat6d& calibration_matrix() const { return calibration_; }
  // Rotation from the sensor frame to the base frame.
  Eigen::Matrix3d sensor_to_base() const { return sensor_to_base_; }
  // The wrench a given set of codes means, in the base frame (force part).
  Vec3d decode_force_base(const AdcCodes& codes) const;
  const ForceSensorParams& params() const { return p_; }

 private:
  ForceSensorParams p_;
  Random rng_;
  Mat6d gauge_;        // counts of each channel per unit (resolution) of the wrench
  Mat6d calibration_;  // its inverse, scaled to SI
  Eigen::Matrix3d sensor_to_base_;
  Vec6d bias_counts_;
  double drift_elapsed_s_ = 0;
  bool have_ideal_ = false;
  Vec3d last_force_N_ = Vec3d::Zero();
  Vec6d ideal_ = Vec6d::Zero();
  static constexpr double kDriftStep_s = 0.01;
};

}  // namespace vfsim::world
