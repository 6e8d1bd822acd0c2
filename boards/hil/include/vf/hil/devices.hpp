#pragma once
// The HIL link's device drivers (docs/hil.md): a board's Encoders, ForceAdc
// and MotorPwm whose hardware is a simulated world at the other end of a
// serial port. Portable: they see only the HAL and the protocol, so the same
// code runs on the host board, on QEMU's MPS2 and on the STM32F4.
#include "vf/hal/hal.hpp"
#include "vf/protocol/messages.hpp"

namespace vf::hil {

// Time since `start_us`; a clock that steps back gives 0, never a huge
// difference (every wait here is bounded by one).
inline std::uint64_t elapsed_us(const hal::Clock& clock, std::uint64_t start_us) {
  const std::uint64_t now = clock.now_us();
  return now > start_us ? now - start_us : 0U;
}

// Encoders and force ADC: the latest HilSensing, with the timeout status
// when the session found none in time for this tick.
class SensingDevices final : public hal::Encoders, public hal::ForceAdc {
 public:
  void set(const protocol::HilSensing& s) {
    sensing_ = s;
    timed_out_ = false;
  }
  void set_timed_out() { timed_out_ = true; }
  const protocol::HilSensing& sensing() const { return sensing_; }

  std::uint8_t read(std::uint32_t (&counts)[hal::kAxisCount]) override;
  std::uint8_t counter_bits() const override { return 32; }
  std::uint8_t read(std::int32_t (&codes)[hal::kMaxForceChannels]) override;
  std::uint8_t channel_count() const override;

 private:
  protocol::HilSensing sensing_;
  bool timed_out_ = true;  // nothing has arrived yet
};

// Motor PWM: what the tick wrote, sent back in the HilActuation.
class ActuationRecord final : public hal::MotorPwm {
 public:
  void write(const float (&duty)[hal::kAxisCount]) override;
  void set_enabled(bool enabled) override { enabled_ = enabled; }
  void set_brake(bool engaged) override { brake_ = engaged; }
  const float (&duty() const)[hal::kAxisCount] { return duty_; }
  bool enabled() const { return enabled_; }
  bool brake() const { return brake_; }

 private:
  float duty_[hal::kAxisCount] = {0, 0, 0};
  bool enabled_ = false;
  bool brake_ = true;
};

// Lock-step time: the world's clock, from the HilSensing of the tick.
class WorldClock final : public hal::Clock {
 public:
  void set(std::uint64_t us) { us_ = us; }
  std::uint64_t now_us() const override { return us_; }

 private:
  std::uint64_t us_ = 0;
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
