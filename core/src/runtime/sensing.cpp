#include "vf/runtime/sensing.hpp"

#include "vf/runtime/rotation.hpp"

namespace vf::runtime {
namespace {

// The same value as static_cast<Real>(n) (both round the same integer to
// the nearest float), with the FPU's one-instruction 32-bit conversion
// whenever n fits: an int64 conversion is a library call on a Cortex-M4F.
Real to_real(std::int64_t n) {
  const auto narrow = static_cast<std::int32_t>(n);
  return narrow == n ? static_cast<Real>(narrow) : static_cast<Real>(n);
}

}  // namespace

CalibrationMatrix SensingConfig::default_calibration() {
  CalibrationMatrix c = CalibrationMatrix::Zero();
  for (int i = 0; i < 6; ++i) c(i, i) = 0.001F;
  return c;
}

ConfigError check(const SensingConfig& c) {
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    const EncoderAxis& a = c.axis[i];
    const int axis = static_cast<int>(i);
    if (!param_ok(ParamKey::CountsPerM, a.counts_per_m)) return table_error(ParamKey::CountsPerM, axis);
    if (a.sign != 1 && a.sign != -1) return ConfigError::at("sensing.axis.sign", "must be +1 or -1", axis);
  }
  static_assert(kMaxForceChannels == 8, "the force_channels row of vf/parameters.hpp is 1..8");
  if (!param_ok(ParamKey::ForceChannels, static_cast<Real>(c.force_channels))) {
    return table_error(ParamKey::ForceChannels);
  }
  for (int col = 0; col < static_cast<int>(kMaxForceChannels); ++col) {
    for (int row = 0; row < 6; ++row) {
      const Real v = c.calibration(row, col);
      if (!is_finite(v)) return ConfigError::at("sensing.calibration", "has a non-finite entry in column", col);
      if (col >= c.force_channels && v != 0) {
        return ConfigError::at("sensing.calibration", "is non-zero in an unused column", col);
      }
    }
  }
  if (!is_rotation(c.sensor_to_base)) {
    return ConfigError::at("sensing.sensor_to_base", "is not a rotation (finite, R'R = I, det R = +1)");
  }
  if (!param_ok(ParamKey::ForceCutoffHz, c.force_cutoff_hz)) {
    return ConfigError::at("sensing.force_cutoff_hz", param_info(ParamKey::ForceCutoffHz).problem);
  }
  if (!param_ok(ParamKey::VelocityCutoffHz, c.velocity_cutoff_hz)) {
    return ConfigError::at("sensing.velocity_cutoff_hz", param_info(ParamKey::VelocityCutoffHz).problem);
  }
  if (!param_ok(ParamKey::TareSamples, static_cast<Real>(c.tare_samples))) return table_error(ParamKey::TareSamples);
  return ConfigError::none();
}

std::int64_t EncoderUnwrapper::update(std::uint32_t raw, std::uint8_t bits) {
  const std::uint32_t mask = bits >= 32 ? 0xFFFFFFFFU : ((1U << bits) - 1U);
  const std::uint32_t half = bits >= 32 ? 0x80000000U : (1U << (bits - 1U));
  raw &= mask;
  if (!seeded_) {
    seeded_ = true;
    last_raw_ = raw;
    // Read as a signed number of `bits` bits.
    const std::int64_t value = static_cast<std::int64_t>(raw);
    count_ = raw >= half ? value - static_cast<std::int64_t>(mask) - 1 : value;
    return count_;
  }
  // The shortest way round the counter: within half its range.
  const std::uint32_t forward = (raw - last_raw_) & mask;
  const std::int64_t step = forward >= half
                                ? static_cast<std::int64_t>(forward) - static_cast<std::int64_t>(mask) - 1
                                : static_cast<std::int64_t>(forward);
  last_raw_ = raw;
  count_ += step;
  return count_;
}

ConfigError Sensing::configure(const SensingConfig& config, Real period_s) {
  const ConfigError e = check(config);
  if (!e.ok()) return e;
  config_ = config;
  period_s_ = period_s;
  inverse_period_ = 1 / period_s;
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    metres_per_count_[i] = static_cast<Real>(config.axis[i].sign) / config.axis[i].counts_per_m;
  }
  velocity_filter_.set_alpha(low_pass_alpha(config.velocity_cutoff_hz, period_s));
  force_filter_.set_alpha(low_pass_alpha(config.force_cutoff_hz, period_s));
  torque_filter_.set_alpha(low_pass_alpha(config.force_cutoff_hz, period_s));
  reset();
  return e;
}

ConfigError Sensing::set_cutoffs(Real force_cutoff_hz, Real velocity_cutoff_hz) {
  SensingConfig next = config_;
  next.force_cutoff_hz = force_cutoff_hz;
  next.velocity_cutoff_hz = velocity_cutoff_hz;
  const ConfigError e = check(next);
  if (!e.ok()) return e;
  config_ = next;
  velocity_filter_.set_alpha(low_pass_alpha(velocity_cutoff_hz, period_s_));
  force_filter_.set_alpha(low_pass_alpha(force_cutoff_hz, period_s_));
  torque_filter_.set_alpha(low_pass_alpha(force_cutoff_hz, period_s_));
  return e;
}

void Sensing::reset() {
  for (EncoderUnwrapper& u : unwrap_) u.reset();
  have_previous_ = false;
  velocity_filter_.reset(Vec3::Zero());
  force_filter_.reset(Vec3::Zero());
  torque_filter_.reset(Vec3::Zero());
}

void Sensing::start_tare() {
  for (std::int64_t& s : tare_sum_) s = 0;
  tare_count_ = 0;
  tare_target_ = config_.tare_samples;
}

const SensedState& Sensing::update(const std::uint32_t (&counts)[kAxisCount], std::uint8_t counter_bits,
                                   std::uint8_t encoder_status, const std::int32_t (&codes)[kMaxForceChannels],
                                   std::uint8_t force_status) {
  update(counts, counter_bits, encoder_status, codes, force_status, state_);
  return state_;
}

void Sensing::update(const std::uint32_t (&counts)[kAxisCount], std::uint8_t counter_bits,
                     std::uint8_t encoder_status, const std::int32_t (&codes)[kMaxForceChannels],
                     std::uint8_t force_status, SensedState& state) {
  state.encoder_status = encoder_status;
  state.force_status = force_status;

  // Positions and velocity.
  Vec3 x;
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    const std::int64_t c = unwrap_[i].update(counts[i], counter_bits);
    state.counts[i] = c;
    x(static_cast<int>(i)) = to_real(c - config_.axis[i].offset_counts) * metres_per_count_[i];
  }
  if (have_previous_) velocity_filter_.update((x - previous_x_) * inverse_period_);
  previous_x_ = x;
  have_previous_ = true;
  state.x_m = x;
  state.v_mps = velocity_filter_.value();

  // Force: tare, calibration matrix, rotation, low-pass.
  const std::size_t channels = config_.force_channels;
  if (taring()) {
    // bound: kMaxForceChannels (configure refuses more)
    for (std::size_t i = 0; i < channels; ++i) tare_sum_[i] += codes[i];
    ++tare_count_;
    if (!taring()) {
      const Real n = static_cast<Real>(tare_count_);
      // bound: kMaxForceChannels (configure refuses more)
      for (std::size_t i = 0; i < channels; ++i) bias_[i] = static_cast<Real>(tare_sum_[i]) / n;
      force_filter_.reset(Vec3::Zero());
      torque_filter_.reset(Vec3::Zero());
    }
    state.taring = true;
    state.f_raw_n.setZero();
    state.f_n.setZero();
    state.torque_nm.setZero();
    return;
  }
  state.taring = false;
  // Every entry written once (unused channels 0): no separate zeroing pass.
  Eigen::Matrix<Real, static_cast<int>(kMaxForceChannels), 1> tared;
  for (std::size_t i = 0; i < kMaxForceChannels; ++i) {
    tared(static_cast<int>(i)) = i < channels ? static_cast<Real>(codes[i]) - bias_[i] : Real(0);
  }
  const Mat3& r = config_.sensor_to_base;
  if (!torque_estimate_) {
    // Each row of the product is its own sum: the force rows alone are the
    // same numbers as in the whole wrench.
    const Vec3 force = config_.calibration.topRows<3>() * tared;
    state.f_raw_n = r * force;
    state.f_n = force_filter_.update(state.f_raw_n);
    state.torque_nm.setZero();
    return;
  }
  const Eigen::Matrix<Real, 6, 1> wrench = config_.calibration * tared;
  state.f_raw_n = r * wrench.head<3>();
  state.f_n = force_filter_.update(state.f_raw_n);
  state.torque_nm = torque_filter_.update(r * wrench.tail<3>());
}

}  // namespace vf::runtime
