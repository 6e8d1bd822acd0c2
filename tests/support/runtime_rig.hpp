#pragma once
// A runtime wired to fakes of every device, with helpers to script the host
// byte stream and read back what the runtime sent.
#include "vf/link/runtime.hpp"

#include "vf/board/sim/memory_drivers.hpp"
#include "fakes/fake_encoders.hpp"
#include "fakes/fake_force_adc.hpp"
#include "fakes/fake_motor_pwm.hpp"
#include "fakes/fake_serial_port.hpp"
#include "fakes/fake_watchdog.hpp"
#include "support/frames.hpp"

namespace vf_test {

struct RuntimeRig {
  explicit RuntimeRig(bool watchdog_reset = false, std::uint8_t encoder_bits = 32)
      : encoders(encoder_bits),
        watchdog(watchdog_reset),
        devices{encoders, force, motors, serial, clock, watchdog},
        runtime(devices, path, tracker) {}

  template <class M>
  void send(const M& m) {
    const Bytes b = frame_of(m, host_sequence++);
    (void)serial.push_rx(b.data(), b.size());
  }
  // One control period: the clock advances, then the runtime ticks.
  void tick(int n = 1) {
    for (int i = 0; i < n; ++i) {
      clock.advance_us(period_us);
      runtime.tick();
    }
  }
  // Everything the runtime sent since the last call, decoded.
  std::vector<DecodedFrame> received() {
    auto frames = decode_all(host_decoder, serial.tx(), serial.tx_size());
    serial.clear_tx();
    return frames;
  }
  void set_position_counts(std::int32_t x, std::int32_t y, std::int32_t z) {
    encoders.set_count(0, static_cast<std::uint32_t>(x));
    encoders.set_count(1, static_cast<std::uint32_t>(y));
    encoders.set_count(2, static_cast<std::uint32_t>(z));
  }

  FakeEncoders encoders;
  FakeForceAdc force;
  FakeMotorPwm motors;
  FakeSerialPort serial;
  vf::board::sim::SimClock clock;
  FakeWatchdog watchdog;
  vf::hal::Devices devices;
  vf::PathBuffer<1024> path;
  vf::ClosestPointTrackerBuffer<1024> tracker;
  vf::runtime::Runtime runtime;
  vf::protocol::FrameDecoder host_decoder;
  std::uint16_t host_sequence = 0;
  std::uint64_t period_us = 1000;
};

}  // namespace vf_test
