#include "vf/board/sim/memory_drivers.hpp"

#include <cstring>

namespace vf::board::sim {

std::uint8_t MemoryEncoders::read(std::uint32_t (&counts)[hal::kAxisCount]) {
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) counts[i] = counts_[i];
  return status_;
}

std::uint8_t MemoryForceAdc::read(std::int32_t (&codes)[hal::kMaxForceChannels]) {
  for (std::size_t i = 0; i < hal::kMaxForceChannels; ++i) codes[i] = codes_[i];
  return status_;
}

void MemoryForceAdc::set_channel_count(std::uint8_t channels) {
  channels_ = channels <= hal::kMaxForceChannels ? channels : static_cast<std::uint8_t>(hal::kMaxForceChannels);
}

void MemoryMotorPwm::write(const float (&duty)[hal::kAxisCount]) {
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const float d = duty[i];
    duty_[i] = d > 1.0F ? 1.0F : (d < -1.0F ? -1.0F : (d == d ? d : 0.0F));
  }
}

std::size_t MemorySerialPort::read(std::uint8_t* data, std::size_t capacity) {
  std::size_t n = rx_size_ - rx_pos_;
  if (n > capacity) n = capacity;
  if (n > 0) std::memcpy(data, rx_ + rx_pos_, n);
  rx_pos_ += n;
  if (rx_pos_ == rx_size_) rx_pos_ = rx_size_ = 0;
  return n;
}

std::size_t MemorySerialPort::write(const std::uint8_t* data, std::size_t size) {
  if (sink_ != nullptr) sink_->put(data, size);
  tx_bytes_ += size;
  return size;
}

bool MemorySerialPort::take_overrun() {
  const bool was = overrun_;
  overrun_ = false;
  return was;
}

bool MemorySerialPort::push_rx(const std::uint8_t* data, std::size_t size) {
  if (rx_pos_ > 0 && size > kRxCapacity - rx_size_) {
    // Move the unread bytes to the front to make room.
    std::memmove(rx_, rx_ + rx_pos_, rx_size_ - rx_pos_);
    rx_size_ -= rx_pos_;
    rx_pos_ = 0;
  }
  if (size > kRxCapacity - rx_size_) {
    overrun_ = true;
    return false;
  }
  if (size > 0) std::memcpy(rx_ + rx_size_, data, size);
  rx_size_ += size;
  return true;
}

}  // namespace vf::board::sim
