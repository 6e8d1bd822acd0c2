#include "vf/board/host/mass_damper_stage.hpp"

namespace vf::board::host {

void MassDamperStage::advance() {
  if (brake_) {
    v_mps_.setZero();  // the holding brake locks every axis
    return;
  }
  const Vec3 motor_n = enabled_ ? Vec3(config_.newtons_per_duty * duty_) : Vec3(Vec3::Zero());
  const Vec3 a = (hand_force_n_ + motor_n - config_.damping_ns_per_m * v_mps_) / config_.mass_kg;
  v_mps_ += a * config_.period_s;
  x_m_ += v_mps_ * config_.period_s;
}

std::uint8_t MassDamperStage::read(std::uint32_t (&counts)[hal::kAxisCount]) {
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const Real c = x_m_(static_cast<int>(i)) * config_.counts_per_m;
    // Quantise like an encoder: the count of the last line passed.
    const auto whole = static_cast<std::int32_t>(c < 0 ? c - Real(1) + Real(1e-6F) : c);
    counts[i] = static_cast<std::uint32_t>(whole);
  }
  return hal::kEncoderOk;
}

std::uint8_t MassDamperStage::read(std::int32_t (&codes)[hal::kMaxForceChannels]) {
  for (std::int32_t& c : codes) c = config_.force_bias_codes;
  for (int i = 0; i < 3; ++i) {
    codes[i] += static_cast<std::int32_t>(hand_force_n_(i) / config_.newtons_per_code);
  }
  return hal::kForceOk;
}

void MassDamperStage::write(const float (&duty)[hal::kAxisCount]) {
  for (int i = 0; i < 3; ++i) {
    const float d = duty[i];
    duty_(i) = d > 1 ? 1.0F : (d < -1 ? -1.0F : d);  // never trust the input
  }
}

}  // namespace vf::board::host
