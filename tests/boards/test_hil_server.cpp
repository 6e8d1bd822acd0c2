// vf::hil::Server (boards/hil, docs/hil.md) against scripted links: the
// session setup and its refusals, lock-step ticks, the host-link gate, and a
// lost HilSensing frame.
#include "vf/hil/server.hpp"
#include "vf/protocol/crc16.hpp"
#include "vf/link/config_image.hpp"

#include "vf/board/sim/memory_drivers.hpp"
#include "fakes/fake_serial_port.hpp"
#include "fakes/fake_watchdog.hpp"
#include "support/frames.hpp"

#include <CppUTest/TestHarness.h>

#include <cstring>
#include <functional>
#include <memory>
#include <string>

namespace {

using namespace vf::protocol;
using vf_test::Bytes;

// Waiting moves the fake clock on by what the server asked for, then lets
// the test act (push the world's next bytes, or stop).
class ScriptedPlatform final : public vf::hil::Platform {
 public:
  explicit ScriptedPlatform(vf::board::sim::SimClock& clock) : clock_(clock) {}
  bool should_stop() override { return stop; }
  void wait_for_input(std::uint32_t timeout_us) override {
    clock_.advance_us(timeout_us);
    ++waits;
    if (on_wait) on_wait();
  }
  std::function<void()> on_wait;
  bool stop = false;
  int waits = 0;

 private:
  vf::board::sim::SimClock& clock_;
};

struct Rig {
  vf_test::FakeSerialPort host;
  vf_test::FakeSerialPort hil;
  vf::board::sim::SimClock clock;
  vf_test::FakeWatchdog watchdog;
  vf::PathBuffer<64> path;
  vf::ClosestPointTrackerBuffer<64> tracker;
  ScriptedPlatform platform{clock};
  vf::hil::Server server{vf::hil::Board{host, hil, clock, watchdog, path, tracker, platform}};
  MessageEncoder world;  // the world's HIL sender
  vf::protocol::FrameDecoder from_firmware;

  template <class M>
  void send(const M& m) {
    std::uint8_t wire[kMaxWireFrame];
    const std::size_t n = world.encode(m, wire, sizeof wire);
    hil.push_rx(wire, n);
  }
  // Setup: the configuration image, two path vertices, HilStart.
  void setup(const vf::runtime::ControllerConfig& c, std::uint32_t timeout_us = 50'000, bool break_crc = false,
             HilMode mode = HilMode::LockStep) {
    std::uint8_t image[vf::runtime::kMaxConfigImage];
    const std::size_t size = vf::runtime::encode_config(c, image, sizeof image);
    for (std::size_t off = 0; off < size; off += kMaxConfigChunk) {
      HilConfigImage m;
      m.offset = static_cast<std::uint16_t>(off);
      m.count = static_cast<std::uint8_t>(size - off < kMaxConfigChunk ? size - off : kMaxConfigChunk);
      std::memcpy(m.data, image + off, m.count);
      send(m);
    }
    HilPath p;
    p.count = 2;
    p.vertices[1][0] = 0.01F;
    send(p);
    HilStart s;
    s.image_size = static_cast<std::uint16_t>(size);
    s.image_crc = static_cast<std::uint16_t>(crc16_update(kCrcInit, image, size) ^ (break_crc ? 1U : 0U));
    s.vertex_count = 2;
    s.vertex_crc = vertex_crc(kCrcInit, p.vertices, 2);
    s.timeout_us = timeout_us;
    s.mode = static_cast<std::uint8_t>(mode);
    send(s);
  }
  HilSensing sensing(std::uint32_t tick, std::uint32_t host_rx_bytes = 0) const {
    HilSensing s;
    s.tick = tick;
    s.time_us = 1000ULL * tick;
    s.host_rx_bytes = host_rx_bytes;
    s.force_channels = 6;
    return s;
  }
  std::vector<vf_test::DecodedFrame> answers() {
    auto frames = vf_test::decode_all(from_firmware, hil.tx(), hil.tx_size());
    hil.clear_tx();
    return frames;
  }
  // Runs the server until it has waited `idle_waits` times with no input.
  void run_until_idle(int idle_waits = 1) {
    int idle = 0;
    platform.on_wait = [&] {
      if (hil.rx_pending() == 0 && ++idle >= idle_waits) platform.stop = true;
    };
    platform.stop = false;
    server.run();
  }
};

vf::runtime::ControllerConfig valid_config() {
  vf::runtime::ControllerConfig c;
  c.rate_hz = 1000;
  c.telemetry_decimation = 1;
  return c;
}

}  // namespace

TEST_GROUP(HilServer) {
  std::unique_ptr<Rig> rig;
  void setup() override { rig = std::make_unique<Rig>(); }
  void teardown() override { rig.reset(); }
};

TEST(HilServer, testThatASessionIsReadyAndTicksOncePerSensingFrame) {
  rig->setup(valid_config());
  for (std::uint32_t k = 0; k < 5; ++k) rig->send(rig->sensing(k));
  rig->run_until_idle();
  const auto frames = rig->answers();
  CHECK_EQUAL(6U, frames.size());
  HilReady ready;
  CHECK_TRUE(vf_test::payload_as(frames[0], ready));
  CHECK_EQUAL(static_cast<unsigned>(HilResult::Ready), ready.result);
  for (std::uint32_t k = 0; k < 5; ++k) {
    HilActuation a;
    CHECK_TRUE(vf_test::payload_as(frames[k + 1], a));
    CHECK_EQUAL(k, a.tick);
    CHECK_EQUAL(1000ULL * k, a.time_us);  // the world's clock
    CHECK_EQUAL(static_cast<unsigned>(kHilBrake), static_cast<unsigned>(a.flags));  // idle: no Start yet
    CHECK_EQUAL(0U, a.faults);
  }
  // Lock-step: every byte the runtime wrote to the host link is counted.
  HilActuation last;
  CHECK_TRUE(vf_test::payload_as(frames[5], last));
  CHECK_EQUAL(rig->host.tx_size(), last.host_tx_bytes);
  CHECK_TRUE(last.host_tx_bytes > 0);  // a Telemetry every tick
  CHECK_EQUAL(5U, rig->server.ticks());
}

TEST(HilServer, testThatTheGateDeliversExactlyTheHostBytesSentBeforeTheTick) {
  rig->setup(valid_config());
  Command start;
  start.command = static_cast<std::uint8_t>(CommandCode::Start);
  const Bytes start_frame = vf_test::frame_of(start, 0);
  rig->host.set_max_read(1);  // the host link delivers a byte at a time
  rig->host.push_rx(start_frame.data(), start_frame.size());
  rig->send(rig->sensing(0, 0));  // the Start is not this tick's yet
  rig->send(rig->sensing(1, static_cast<std::uint32_t>(start_frame.size())));
  rig->run_until_idle();
  const auto frames = rig->answers();
  CHECK_EQUAL(3U, frames.size());
  HilActuation a0, a1;
  CHECK_TRUE(vf_test::payload_as(frames[1], a0));
  CHECK_TRUE(vf_test::payload_as(frames[2], a1));
  CHECK_EQUAL(0U, a0.faults);
  CHECK_EQUAL(0U, a0.run_state);  // idle at tick 0
  CHECK_EQUAL(1U, a1.run_state);  // taring from tick 1: the whole frame arrived in that tick
}

TEST(HilServer, testThatALostSensingFrameFaultsTheTickAndIsCounted) {
  rig->setup(valid_config(), 20'000);
  rig->send(rig->sensing(0));
  std::uint8_t wire[kMaxWireFrame];
  MessageEncoder other;
  other.set_next_sequence(rig->world.next_sequence());
  const std::size_t n = other.encode(rig->sensing(1), wire, sizeof wire);
  wire[n / 2] ^= 0x5A;  // its CRC fails
  rig->hil.push_rx(wire, n);
  rig->run_until_idle(30);  // long enough for the 20 ms time-out
  const auto frames = rig->answers();
  CHECK_TRUE(frames.size() >= 3);
  HilActuation timed_out;
  CHECK_TRUE(vf_test::payload_as(frames[2], timed_out));
  CHECK_EQUAL(1U, timed_out.tick);
  CHECK_TRUE((timed_out.flags & kHilSensingTimeout) != 0);
  CHECK_TRUE((timed_out.flags & kHilEnabled) == 0);
  CHECK_TRUE((timed_out.flags & kHilBrake) != 0);
  CHECK_EQUAL(vf::runtime::kFaultEncoder | vf::runtime::kFaultForceTimeout,
              timed_out.faults & (vf::runtime::kFaultEncoder | vf::runtime::kFaultForceTimeout));
  CHECK_EQUAL(3U, timed_out.run_state);  // Fault
  CHECK_TRUE(timed_out.hil_frames_dropped >= 1);
  CHECK_TRUE(rig->server.sensing_timeouts() >= 1);
}

TEST(HilServer, testThatABadImageCrcIsRefused) {
  rig->setup(valid_config(), 50'000, true);
  rig->run_until_idle();
  const auto frames = rig->answers();
  CHECK_EQUAL(1U, frames.size());
  HilReady r;
  CHECK_TRUE(vf_test::payload_as(frames[0], r));
  CHECK_EQUAL(static_cast<unsigned>(HilResult::BadImage), r.result);
  CHECK_EQUAL(0U, rig->server.sessions());
}

TEST(HilServer, testThatARejectedConfigurationNamesTheField) {
  vf::runtime::ControllerConfig c = valid_config();
  c.servo.gains.k_p.x() = -1;
  rig->setup(c);
  rig->run_until_idle();
  const auto frames = rig->answers();
  CHECK_EQUAL(1U, frames.size());
  HilReady r;
  CHECK_TRUE(vf_test::payload_as(frames[0], r));
  CHECK_EQUAL(static_cast<unsigned>(HilResult::Rejected), r.result);
  const std::string text(reinterpret_cast<const char*>(r.text));
  CHECK_TRUE_TEXT(text.find("servo.k_p") != std::string::npos, text.c_str());
}

TEST(HilServer, testThatTheNextSetupEndsTheSessionAndStartsAFreshOne) {
  rig->setup(valid_config());
  rig->send(rig->sensing(0));
  rig->send(rig->sensing(1));
  rig->setup(valid_config());
  rig->send(rig->sensing(0));
  rig->run_until_idle();
  const auto frames = rig->answers();
  CHECK_EQUAL(5U, frames.size());  // ready, 2 ticks, ready, 1 tick
  HilActuation a;
  CHECK_TRUE(vf_test::payload_as(frames[4], a));
  CHECK_EQUAL(0U, a.tick);
  CHECK_EQUAL(2U, rig->server.sessions());
}

TEST(HilServer, testThatFreeRunningTicksOnItsOwnClockAndTimesOutWithoutSensing) {
  rig->setup(valid_config(), 10'000, false, HilMode::FreeRunning);
  rig->send(rig->sensing(0));
  // No further sensing: the firmware keeps ticking every period on its own
  // clock, and once the last sensing is older than 10 ms the ticks fault.
  int waits = 0;
  rig->platform.on_wait = [&] {
    if (++waits >= 40) rig->platform.stop = true;
  };
  rig->server.run();
  const auto frames = rig->answers();
  CHECK_TRUE(frames.size() >= 30);
  HilActuation early, late;
  CHECK_TRUE(vf_test::payload_as(frames[2], early));
  CHECK_TRUE(vf_test::payload_as(frames.back(), late));
  CHECK_TRUE((early.flags & kHilSensingTimeout) == 0);
  CHECK_EQUAL(0U, early.faults);
  CHECK_TRUE((late.flags & kHilSensingTimeout) != 0);
  CHECK_TRUE((late.faults & vf::runtime::kFaultEncoder) != 0);
  CHECK_TRUE((late.flags & kHilEnabled) == 0);
  CHECK_TRUE(late.time_us > early.time_us);  // the firmware's own clock moves
}
