#include "vf/hil/devices.hpp"

namespace vf::hil {

void SensingInput::set(const protocol::HilSensing& s) {
  sensing_ = s;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) encoders.set_count(i, s.encoder_counts[i]);
  for (std::size_t i = 0; i < hal::kMaxForceChannels; ++i) force.set_code(i, s.force_codes[i]);
  force.set_channel_count(s.force_channels);
  encoders.set_status(s.encoder_status);
  force.set_status(s.force_status);
}

void SensingInput::set_timed_out() {
  encoders.set_status(static_cast<std::uint8_t>(sensing_.encoder_status | static_cast<unsigned>(hal::kEncoderTimeout)));
  force.set_status(static_cast<std::uint8_t>(sensing_.force_status | static_cast<unsigned>(hal::kForceTimeout)));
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
