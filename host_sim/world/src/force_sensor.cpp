#include "vfsim/world/force_sensor.hpp"

#include <Eigen/Geometry>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>

namespace vfsim::world {

ForceSensor::ForceSensor(const ForceSensorParams& p, std::uint64_t seed) : p_(p), rng_(seed) {
  // The gauges mix the wrench components, as real strain-gauge sensors do.
  // An orthonormal mixing keeps one code worth one resolution step on every
  // wrench axis, so the sensor's resolution is exactly the paper's 12.5 mN.
  Mat6d a;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) a(i, j) = std::cos(1.0 + 0.7 * i + 1.3 * j + 0.1 * i * j);
  Eigen::HouseholderQR<Mat6d> qr(a);
  gauge_ = qr.householderQ() * Mat6d::Identity();
  Vec6d res;
  res << p_.force_resolution_N, p_.force_resolution_N, p_.force_resolution_N, p_.torque_resolution_N_m,
      p_.torque_resolution_N_m, p_.torque_resolution_N_m;
  // codes - zero = G diag(1/res) w  =>  w = diag(res) G' (codes - zero).
  calibration_ = res.asDiagonal() * gauge_.transpose();
  const double angle = p_.mount_rotation_deg * 3.14159265358979323846 / 180.0;
  sensor_to_base_ = Eigen::AngleAxisd(angle, Vec3d::UnitZ()).toRotationMatrix();
  for (int i = 0; i < 6; ++i) bias_counts_(i) = p_.bias_rms_counts * rng_.gaussian();
}

ForceSample ForceSensor::sample(const Vec3d& force_base_N, double dt_s) {
  // The gauges' ideal outputs, recomputed only when the force changes (the
  // operator's push is held over several ticks).
  if (!have_ideal_ || force_base_N != last_force_N_) {
    const Vec3d f_s = sensor_to_base_.transpose() * force_base_N;
    const Vec3d torque_s = p_.grip_offset_m.cross(f_s);
    Vec6d w_units;
    w_units << f_s / p_.force_resolution_N, torque_s / p_.torque_resolution_N_m;
    ideal_ = gauge_ * w_units;
    last_force_N_ = force_base_N;
    have_ideal_ = true;
  }
  // The bias random walk moves far slower than a count per sample; it is
  // stepped every kDriftStep_s with the matching variance.
  drift_elapsed_s_ += std::max(dt_s, 0.0);
  if (drift_elapsed_s_ >= kDriftStep_s) {
    const double drift = p_.bias_drift_counts_per_sqrt_s * std::sqrt(drift_elapsed_s_);
    for (int i = 0; i < 6; ++i) bias_counts_(i) += drift * rng_.gaussian();
    drift_elapsed_s_ = 0;
  }
  ForceSample out;
  const Vec6d& ideal = ideal_;
  for (int i = 0; i < 6; ++i) {
    const double analog = zero_code() + bias_counts_(i) + ideal(i) + p_.noise_rms_counts * rng_.gaussian_fast();
    const double code = std::floor(analog + 0.5);
    if (code <= 0 || code >= max_code()) out.saturated = true;
    out.codes[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(std::clamp(code, 0.0, static_cast<double>(max_code())));
  }
  return out;
}

Vec3d ForceSensor::decode_force_base(const AdcCodes& codes) const {
  Vec6d c;
  for (int i = 0; i < 6; ++i) c(i) = codes[static_cast<std::size_t>(i)] - zero_code();
  const Vec6d w = calibration_ * c;
  return sensor_to_base_ * w.head<3>();
}

}  // namespace vfsim::world
