#pragma once
// The sim board's drivers: every HAL device as memory, written and read by a
// simulated world instead of by hardware (the shape of ArduPilot's SITL
// board: the firmware runs unchanged, the devices are the simulator's).
// Whoever simulates the hardware sets what the sensors read before a tick
// and reads what the motors were told after it. Portable (HAL only, fixed
// storage, no heap), so the same drivers serve vfsim, the fault injector,
// the HIL link, the host benchmarks and the on-target self-test and
// benchmark.
#include "vf/hal/hal.hpp"

#include <cstddef>
#include <cstdint>

namespace vf::board::sim {

// Quadrature counters: the raw 32-bit count of each axis.
class MemoryEncoders final : public hal::Encoders {
 public:
  std::uint8_t read(std::uint32_t (&counts)[hal::kAxisCount]) override;
  std::uint8_t counter_bits() const override { return 32; }

  void set_count(std::size_t axis, std::uint32_t raw) { counts_[axis] = raw; }
  // hal::kEncoder* bits the next reads report.
  void set_status(std::uint8_t status) { status_ = status; }

 private:
  std::uint32_t counts_[hal::kAxisCount] = {0, 0, 0};
  std::uint8_t status_ = hal::kEncoderOk;
};

// A force/torque ADC: the raw code of each channel.
class MemoryForceAdc final : public hal::ForceAdc {
 public:
  std::uint8_t read(std::int32_t (&codes)[hal::kMaxForceChannels]) override;
  std::uint8_t channel_count() const override { return channels_; }

  void set_code(std::size_t channel, std::int32_t code) { codes_[channel] = code; }
  // hal::kForce* bits the next reads report.
  void set_status(std::uint8_t status) { status_ = status; }
  // At most hal::kMaxForceChannels.
  void set_channel_count(std::uint8_t channels);

 private:
  std::int32_t codes_[hal::kMaxForceChannels] = {};
  std::uint8_t channels_ = 6;
  std::uint8_t status_ = hal::kForceOk;
};

// The motor bridges: what the tick commanded. Like a real driver it never
// trusts its input: duties are clamped to [-1, 1], NaN becomes 0. Powered
// up disabled with the brake on.
class MemoryMotorPwm final : public hal::MotorPwm {
 public:
  void write(const float (&duty)[hal::kAxisCount]) override;
  void set_enabled(bool enabled) override { enabled_ = enabled; }
  void set_brake(bool engaged) override { brake_ = engaged; }

  const float (&duty() const)[hal::kAxisCount] { return duty_; }
  float duty(std::size_t axis) const { return duty_[axis]; }
  bool enabled() const { return enabled_; }
  bool brake() const { return brake_; }

 private:
  float duty_[hal::kAxisCount] = {0, 0, 0};
  bool enabled_ = false;
  bool brake_ = true;
};

// Where a MemorySerialPort's transmitted bytes go (a hash, a decoder, a
// recorder); none: they are only counted.
class ByteSink {
 public:
  virtual void put(const std::uint8_t* data, std::size_t size) = 0;

 protected:
  ~ByteSink() = default;
};

// A serial link in memory. The world queues what the firmware receives
// (push_rx); what the firmware sends goes to the sink. A push that does not
// fit is refused whole and reported as an overrun, as a UART's would be.
class MemorySerialPort final : public hal::SerialPort {
 public:
  static constexpr std::size_t kRxCapacity = std::size_t{1} << 15;

  std::size_t read(std::uint8_t* data, std::size_t capacity) override;
  std::size_t write(const std::uint8_t* data, std::size_t size) override;
  bool take_overrun() override;

  // False (nothing queued) when the bytes do not fit.
  bool push_rx(const std::uint8_t* data, std::size_t size);
  std::size_t rx_pending() const { return rx_size_ - rx_pos_; }
  void set_sink(ByteSink* sink) { sink_ = sink; }
  std::uint64_t tx_bytes() const { return tx_bytes_; }

 private:
  std::uint8_t rx_[kRxCapacity] = {};
  std::size_t rx_pos_ = 0;
  std::size_t rx_size_ = 0;
  bool overrun_ = false;
  ByteSink* sink_ = nullptr;
  std::uint64_t tx_bytes_ = 0;
};

// Simulated time: it moves when the world says so.
class SimClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now_us_; }
  void set_us(std::uint64_t t_us) { now_us_ = t_us; }
  void advance_us(std::uint64_t dt_us) { now_us_ += dt_us; }

 private:
  std::uint64_t now_us_ = 0;
};

// A watchdog that never bites: it counts the kicks.
class SimWatchdog final : public hal::Watchdog {
 public:
  void kick() override { ++kicks_; }
  bool caused_last_reset() const override { return false; }
  std::uint32_t kicks() const { return kicks_; }

 private:
  std::uint32_t kicks_ = 0;
};

}  // namespace vf::board::sim
