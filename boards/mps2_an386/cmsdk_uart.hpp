#pragma once
// ARM CMSDK APB UART (CMSDK Technical Reference Manual, ARM DDI 0479, 4.3):
// DATA +0x0, STATE +0x4 (bit 0 TX full, bit 1 RX full,
// bit 3 RX overrun), CTRL +0x8 (bit 0 TX
// enable, bit 1 RX enable), BAUDDIV +0x10 (>= 16). One byte of buffering
// each way, so the driver polls and never blocks longer than one byte time.
#include "vf/hal/serial_port.hpp"

#include <cstddef>
#include <cstdint>

namespace vf::mps2 {

class CmsdkUart final : public hal::SerialPort {
 public:
  explicit constexpr CmsdkUart(std::uintptr_t base) : base_(base) {}

  // Enables TX and RX at `baud` from the peripheral clock.
  void init(std::uint32_t peripheral_clock_hz, std::uint32_t baud);

  // Non-blocking: returns how many bytes were taken (0 when TX is busy).
  std::size_t write(const std::uint8_t* data, std::size_t size) override;
  // Non-blocking: returns how many bytes were read (0 when none waiting).
  std::size_t read(std::uint8_t* data, std::size_t capacity) override;
  // STATE's RX overrun bit (bit 3), cleared by writing 1.
  bool take_overrun() override;
  // A received byte raises the UART's RX interrupt (to wake the core from
  // WFI); clear_interrupts() acknowledges it.
  void enable_rx_interrupt();
  void clear_interrupts();
  bool rx_ready() const;
  // Blocking write of all bytes (start-up text, not the control loop).
  void write_all(const std::uint8_t* data, std::size_t size);

 private:
  volatile std::uint32_t& reg(std::uintptr_t offset) const {
    return *reinterpret_cast<volatile std::uint32_t*>(base_ + offset);
  }
  std::uintptr_t base_;
};

}  // namespace vf::mps2
