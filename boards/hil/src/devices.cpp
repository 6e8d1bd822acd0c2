#include "vf/hil/devices.hpp"

namespace vf::hil {

std::uint8_t SensingDevices::read(std::uint32_t (&counts)[hal::kAxisCount]) {
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) counts[i] = sensing_.encoder_counts[i];
  return static_cast<std::uint8_t>(sensing_.encoder_status | (timed_out_ ? static_cast<unsigned>(hal::kEncoderTimeout) : 0U));
}

std::uint8_t SensingDevices::read(std::int32_t (&codes)[hal::kMaxForceChannels]) {
  for (std::size_t i = 0; i < hal::kMaxForceChannels; ++i) codes[i] = sensing_.force_codes[i];
  return static_cast<std::uint8_t>(sensing_.force_status | (timed_out_ ? static_cast<unsigned>(hal::kForceTimeout) : 0U));
}

std::uint8_t SensingDevices::channel_count() const {
  return sensing_.force_channels <= hal::kMaxForceChannels ? sensing_.force_channels
                                                           : static_cast<std::uint8_t>(hal::kMaxForceChannels);
}

void ActuationRecord::write(const float (&duty)[hal::kAxisCount]) {
  // A driver never trusts its input (hal/motor_pwm.hpp); NaN becomes 0.
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const float d = duty[i];
    duty_[i] = d > 1.0F ? 1.0F : (d < -1.0F ? -1.0F : (d == d ? d : 0.0F));
  }
}

void GatedSerialPort::reset(std::uint32_t timeout_us) {
  timeout_us_ = timeout_us;
  allowed_ = 0;
  consumed_ = 0;
  tx_total_ = 0;
  stalls_ = 0;
}

std::size_t GatedSerialPort::read(std::uint8_t* data, std::size_t capacity) {
  const std::uint32_t available = allowed_ - consumed_;
  const std::size_t want = capacity < available ? capacity : available;
  std::size_t got = 0;
  const std::uint64_t start_us = clock_.now_us();
  while (got < want) {
    const std::size_t n = port_.read(data + got, want - got);
    got += n;
    if (got == want) break;
    if (n > 0) continue;  // more may be waiting already: read before sleeping
    if (elapsed_us(clock_, start_us) > timeout_us_ || platform_.should_stop()) {
      ++stalls_;
      break;
    }
    platform_.wait_for_input(timeout_us_);
  }
  consumed_ += static_cast<std::uint32_t>(got);
  return got;
}

std::size_t GatedSerialPort::write(const std::uint8_t* data, std::size_t size) {
  std::size_t sent = 0;
  const std::uint64_t start_us = clock_.now_us();
  while (sent < size) {
    sent += port_.write(data + sent, size - sent);
    if (sent == size) break;
    if (elapsed_us(clock_, start_us) > timeout_us_ || platform_.should_stop()) {
      ++stalls_;
      break;
    }
  }
  tx_total_ += static_cast<std::uint32_t>(sent);
  return sent;
}

}  // namespace vf::hil
