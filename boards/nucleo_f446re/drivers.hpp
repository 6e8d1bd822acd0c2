#pragma once
// Register-level drivers of the NUCLEO-F446RE board (RM0390), each behind
// its HAL interface. The pins are in board.hpp.
#include "clock_tree.hpp"

#include "vf/hal/encoders.hpp"
#include "vf/hal/force_adc.hpp"
#include "vf/hal/motor_pwm.hpp"
#include "vf/hal/serial_port.hpp"
#include "vf/hal/watchdog.hpp"

#include <cstddef>
#include <cstdint>

namespace vf::stm32f4 {

// Three timers in encoder mode 3 (x4 decoding of A/B quadrature, RM0390
// 18.3.16). TIM2 is 32-bit, TIM3/TIM4 16-bit: all are reported as 16-bit
// counters (the runtime unwraps them), which at 1 kHz allows 32,767 counts
// per tick.
class TimerEncoders final : public hal::Encoders {
 public:
  void init();
  std::uint8_t read(std::uint32_t (&counts)[hal::kAxisCount]) override;
  std::uint8_t counter_bits() const override { return 16; }
};

// Six force channels: ADC1 scans them into memory through DMA2 stream 0
// (channel 0), one scan started per tick. read() returns the scan started
// at the previous tick and starts the next, so the conversion (42 us, see
// force_adc.cpp) overlaps the rest of the tick: the force is one tick old.
// Codes are centred on mid-scale (the strain-gauge amplifier's zero), so they
// are signed.
class AdcDmaForce final : public hal::ForceAdc {
 public:
  static constexpr std::uint8_t kChannels = 6;
  void init();
  std::uint8_t read(std::int32_t (&codes)[hal::kMaxForceChannels]) override;
  std::uint8_t channel_count() const override { return kChannels; }

 private:
  void start_scan();
  volatile std::uint16_t samples_[kChannels] = {};
  bool started_ = false;
};

// TIM1 channels 1-3 as edge-aligned PWM at 20 kHz (above hearing), one per
// H-bridge, with a direction pin each (sign-magnitude drive), a shared bridge
// enable and a brake output.
class TimerPwm final : public hal::MotorPwm {
 public:
  static constexpr std::uint32_t kPwmHz = 20'000;
  void init(const Clocks& clocks);
  void write(const float (&duty)[hal::kAxisCount]) override;
  void set_enabled(bool enabled) override;
  void set_brake(bool engaged) override;
  std::uint32_t period_counts() const { return period_counts_; }

 private:
  std::uint32_t period_counts_ = 0;
  bool enabled_ = false;
};

// A USART's register-level core (RM0390 25): baud rate, polled bytes. Also
// what the netduinoplus2 smoke test runs under QEMU, which models the USART
// but not the DMA controller.
class Usart {
 public:
  explicit constexpr Usart(std::uintptr_t base) : base_(base) {}
  void init(std::uint32_t pclk_hz, std::uint32_t baud);
  bool write_byte(std::uint8_t byte);      // false when TX is not empty
  bool read_byte(std::uint8_t* byte);      // false when nothing arrived
  bool take_overrun();
  std::uintptr_t base() const { return base_; }
  // BRR for 16x oversampling: USARTDIV = f / (16 baud) in 12.4 fixed point,
  // which is f / baud rounded (RM0390 25.4.4).
  static constexpr std::uint32_t brr(std::uint32_t pclk_hz, std::uint32_t baud) {
    return (pclk_hz + baud / 2U) / baud;
  }

 private:
  std::uintptr_t base_;
};

// The host link: USART2 (the ST-LINK virtual COM port) with DMA both ways.
// RX: DMA1 stream 5 (channel 4) fills a circular buffer; read() takes what
// the DMA has written since the last call. TX: DMA1 stream 6 (channel 4)
// sends from one of two buffers while write() fills the other.
class UsartDmaLink final : public hal::SerialPort {
 public:
  static constexpr std::size_t kRxBytes = 256;
  static constexpr std::size_t kTxBytes = 256;  // a whole telemetry frame (<= 250 bytes framed)
  // USART2 only: the DMA streams below are USART2's.
  void init(std::uint32_t pclk_hz, std::uint32_t baud);
  std::size_t read(std::uint8_t* data, std::size_t capacity) override;
  std::size_t write(const std::uint8_t* data, std::size_t size) override;
  bool take_overrun() override;

 private:
  void kick_tx();
  // The DMA buffers live outside the object (usart.cpp): an object with a
  // vtable is initialised data, and 1.5 KiB of it would be copied from flash.
  Usart usart_{0};  // the base is set by init()
  std::size_t rx_tail_ = 0;  // next byte to hand out
  std::size_t tx_fill_ = 0;  // bytes waiting in tx_[tx_back_]
  unsigned tx_back_ = 0;
  bool tx_busy_ = false;
};

// The HIL link (docs/hil.md): USART1 on PA9/PA10 to a USB-serial adapter,
// polled. Enough for lock-step, where the HIL server waits for every byte of
// a frame with nothing else to do, and the world sends nothing while the
// firmware ticks; the one-byte receive register would overrun otherwise.
class PolledUsartLink final : public hal::SerialPort {
 public:
  void init(std::uint32_t pclk2_hz, std::uint32_t baud);
  std::size_t read(std::uint8_t* data, std::size_t capacity) override;
  std::size_t write(const std::uint8_t* data, std::size_t size) override;
  bool take_overrun() override { return usart_.take_overrun(); }

 private:
  Usart usart_{0};
};

// The independent watchdog on the 32 kHz LSI (RM0390 19): a 50 ms timeout,
// 50 control periods. Once started it cannot be stopped.
class IndependentWatchdog final : public hal::Watchdog {
 public:
  void init();
  void kick() override;
  bool caused_last_reset() const override { return caused_reset_; }

 private:
  bool caused_reset_ = false;
};

}  // namespace vf::stm32f4
