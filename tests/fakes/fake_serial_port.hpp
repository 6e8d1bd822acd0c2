#pragma once
// Test double of vf::hal::SerialPort: the test pushes the bytes the device
// receives and inspects the bytes it sent. Fixed storage, so a tick that uses
// it still allocates nothing.
#include "vf/hal/serial_port.hpp"

#include <cstring>

namespace vf_test {

class FakeSerialPort final : public vf::hal::SerialPort {
 public:
  static constexpr std::size_t kRxCapacity = 1U << 16;
  static constexpr std::size_t kTxCapacity = 1U << 18;

  std::size_t read(std::uint8_t* data, std::size_t capacity) override {
    std::size_t n = rx_size_ - rx_pos_;
    if (n > capacity) n = capacity;
    if (n > max_read_) n = max_read_;
    std::memcpy(data, rx_ + rx_pos_, n);
    rx_pos_ += n;
    return n;
  }
  std::size_t write(const std::uint8_t* data, std::size_t size) override {
    std::size_t n = kTxCapacity - tx_size_;
    if (n > size) n = size;
    if (n > max_write_) n = max_write_;
    std::memcpy(tx_ + tx_size_, data, n);
    tx_size_ += n;
    return n;
  }
  bool take_overrun() override {
    const bool was = overrun_;
    overrun_ = false;
    return was;
  }

  // Queues bytes for the device to receive. Returns false when full.
  bool push_rx(const std::uint8_t* data, std::size_t size) {
    if (rx_pos_ == rx_size_) rx_pos_ = rx_size_ = 0;
    if (size > kRxCapacity - rx_size_) return false;
    std::memcpy(rx_ + rx_size_, data, size);
    rx_size_ += size;
    return true;
  }
  std::size_t rx_pending() const { return rx_size_ - rx_pos_; }
  // Limits how many bytes one read() returns, to script chunk splitting.
  void set_max_read(std::size_t n) { max_read_ = n; }
  void set_overrun() { overrun_ = true; }
  // Limits how many bytes one write() takes, to script a slow or stalled link.
  void set_max_write(std::size_t n) { max_write_ = n; }

  const std::uint8_t* tx() const { return tx_; }
  std::size_t tx_size() const { return tx_size_; }
  void clear_tx() { tx_size_ = 0; }

 private:
  std::uint8_t rx_[kRxCapacity] = {};
  std::size_t rx_size_ = 0;
  std::size_t rx_pos_ = 0;
  std::size_t max_read_ = kRxCapacity;
  std::uint8_t tx_[kTxCapacity] = {};
  std::size_t tx_size_ = 0;
  std::size_t max_write_ = kTxCapacity;
  bool overrun_ = false;
};

}  // namespace vf_test
