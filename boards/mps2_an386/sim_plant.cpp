#include "sim_plant.hpp"

#include <cmath>

namespace vf::mps2 {
namespace {
Real clamp_unit(Real x) { return x > 1.0F ? 1.0F : (x < -1.0F ? -1.0F : x); }
}  // namespace

void SimPlant::advance() {
  if (!enabled_ || brake_) return;
  position_m_ += (config_.axis_speed_mps * config_.period_s) * duty_;
}

std::uint8_t SimPlant::read(std::uint32_t (&counts)[hal::kAxisCount]) {
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const long c = std::lround(position_m_[static_cast<Eigen::Index>(i)] / config_.metres_per_count);
    // Two's-complement wrap, as a hardware counter does.
    counts[i] = static_cast<std::uint32_t>(static_cast<std::int32_t>(c));
  }
  return hal::kEncoderOk;
}

std::uint8_t SimPlant::read(std::int32_t (&codes)[hal::kMaxForceChannels]) {
  for (std::size_t i = 0; i < hal::kMaxForceChannels; ++i) codes[i] = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    codes[i] = static_cast<std::int32_t>(
        std::lround(hand_force_n_[static_cast<Eigen::Index>(i)] / config_.newtons_per_code));
  }
  return hal::kForceOk;
}

void SimPlant::write(const float (&duty)[hal::kAxisCount]) {
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    duty_[static_cast<Eigen::Index>(i)] = clamp_unit(duty[i]);
  }
}

}  // namespace vf::mps2
