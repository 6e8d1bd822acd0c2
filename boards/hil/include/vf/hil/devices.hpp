#pragma once
// The HIL link's device drivers (docs/hil.md): a board's Encoders, ForceAdc
// and MotorPwm whose hardware is a simulated world at the other end of a
// serial port. Portable: they see only the HAL and the protocol, so the same
// code runs on the host board, on QEMU's MPS2 and on the STM32F4.
#include "vf/board/sim/memory_drivers.hpp"
#include "vf/hal/hal.hpp"
#include "vf/protocol/messages.hpp"

namespace vf::hil {

// Time since `start_us`; a clock that steps back gives 0, never a huge
// difference (every wait here is bounded by one).
inline std::uint64_t elapsed_us(const hal::Clock& clock, std::uint64_t start_us) {
  const std::uint64_t now = clock.now_us();
  return now > start_us ? now - start_us : 0U;
}

// Encoders and force ADC: the sim board's memory drivers, holding the
// latest HilSensing, with the timeout status when the session found none in
// time for this tick. Motor PWM and the lock-step clock are the sim board's
// MemoryMotorPwm (what the tick wrote goes back in the HilActuation) and
// SimClock (the world's time, from the HilSensing of the tick).
class SensingInput {
 public:
  SensingInput() {  // nothing has arrived yet
    force.set_channel_count(sensing_.force_channels);
    set_timed_out();
  }
  void set(const protocol::HilSensing& s);
  void set_timed_out();
  const protocol::HilSensing& sensing() const { return sensing_; }

  board::sim::MemoryEncoders encoders;
  board::sim::MemoryForceAdc force;

 private:
  protocol::HilSensing sensing_;
};

// What a board provides besides its ports and clock.
class Platform {
 public:
  // True when the session should end (a host process got SIGTERM, or a
  // port hung up). A bare-metal board never stops.
  virtual bool should_stop() { return false; }
  // Nothing to do until bytes arrive or `timeout_us` passes. A board that
  // cannot sleep returns at once, and the caller polls.
  virtual void wait_for_input(std::uint32_t timeout_us) { (void)timeout_us; }

 protected:
  ~Platform() = default;
};

// The host link in lock-step: the runtime may read only the bytes the world
// sent before this tick (HilSensing::host_rx_bytes), and they are all made
// to arrive, however the two ports' bytes interleave in transit; writes are
// counted (HilActuation::host_tx_bytes) and never cut short. This makes the
// firmware see exactly the byte stream an in-process port gives it.
class GatedSerialPort final : public hal::SerialPort {
 public:
  GatedSerialPort(hal::SerialPort& port, const hal::Clock& clock, Platform& platform)
      : port_(port), clock_(clock), platform_(platform) {}
  void reset(std::uint32_t timeout_us);
  void allow(std::uint32_t rx_total) { allowed_ = rx_total; }
  std::uint32_t tx_total() const { return tx_total_; }
  std::uint32_t stalls() const { return stalls_; }

  std::size_t read(std::uint8_t* data, std::size_t capacity) override;
  std::size_t write(const std::uint8_t* data, std::size_t size) override;
  bool take_overrun() override { return port_.take_overrun(); }

 private:
  hal::SerialPort& port_;
  const hal::Clock& clock_;
  Platform& platform_;
  std::uint32_t timeout_us_ = 1'000'000;
  std::uint32_t allowed_ = 0;
  std::uint32_t consumed_ = 0;
  std::uint32_t tx_total_ = 0;
  std::uint32_t stalls_ = 0;  // a read or write that gave up at the timeout
};

}  // namespace vf::hil
