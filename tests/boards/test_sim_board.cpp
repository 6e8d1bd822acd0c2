// The sim board (boards/sim): its memory drivers behave as the HAL contract
// says a driver must, and its mass-damper plant and sensing are the paper's
// stage. vfsim, the fault injector, the HIL link, the benchmarks and the
// on-target images all run on these drivers.
#include "vf/board/sim/board.hpp"
#include "vf/board/sim/stage.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

using namespace vf::board::sim;

namespace {

struct Recorder final : ByteSink {
  std::vector<std::uint8_t> bytes;
  void put(const std::uint8_t* data, std::size_t size) override { bytes.insert(bytes.end(), data, data + size); }
};

}  // namespace

TEST_GROUP(SimBoard){};

TEST(SimBoard, testThatTheMotorDriverPowersUpSafeAndNeverPassesABadDuty) {
  MemoryMotorPwm motors;
  CHECK_FALSE(motors.enabled());
  CHECK_TRUE(motors.brake());
  const float duty[3] = {1.5F, -7.0F, std::numeric_limits<float>::quiet_NaN()};
  motors.write(duty);
  DOUBLES_EQUAL(1.0, motors.duty(0), 0.0);
  DOUBLES_EQUAL(-1.0, motors.duty(1), 0.0);
  DOUBLES_EQUAL(0.0, motors.duty(2), 0.0);
  const Actuation a = actuation(motors);
  CHECK_FALSE(a.enabled);
  CHECK_TRUE(a.brake);
}

TEST(SimBoard, testThatTheSerialPortDeliversQueuedBytesInOrderAndRefusesWhatDoesNotFit) {
  auto port = std::make_unique<MemorySerialPort>();
  const std::uint8_t frame[4] = {1, 2, 3, 0};
  CHECK_TRUE(port->push_rx(frame, sizeof frame));
  std::uint8_t got[8] = {};
  LONGS_EQUAL(2, port->read(got, 2));
  LONGS_EQUAL(2, port->read(got + 2, sizeof got - 2));
  MEMCMP_EQUAL(frame, got, sizeof frame);
  LONGS_EQUAL(0, port->read(got, sizeof got));
  CHECK_FALSE(port->take_overrun());
  // A push larger than the room left is refused whole, as an overrun.
  std::vector<std::uint8_t> big(MemorySerialPort::kRxCapacity, 7);
  CHECK_TRUE(port->push_rx(big.data(), big.size() - 1));
  CHECK_FALSE(port->push_rx(frame, 2));
  CHECK_TRUE(port->take_overrun());
  CHECK_FALSE(port->take_overrun());
  LONGS_EQUAL(MemorySerialPort::kRxCapacity - 1, port->rx_pending());
  // Read a little: the room comes back for the next push.
  LONGS_EQUAL(8, port->read(got, sizeof got));
  CHECK_TRUE(port->push_rx(frame, 2));
  // What the firmware sends goes to the sink and is counted.
  Recorder sink;
  port->set_sink(&sink);
  LONGS_EQUAL(4, port->write(frame, sizeof frame));
  LONGS_EQUAL(4, sink.bytes.size());
  LONGS_EQUAL(4, port->tx_bytes());
}

TEST(SimBoard, testThatTheMassDamperReachesTheForceOverDampingSpeedAndTheBrakeHoldsIt) {
  MassDamperPlant plant;  // 0.5 kg, 5 N s/m, 20 N per duty, 50 N brake
  const double hand[3] = {1.0, 0.0, 0.0};
  Actuation free;
  free.brake = false;
  free.enabled = true;
  free.duty[1] = 0.5;  // 10 N along y
  for (int k = 0; k < 5000; ++k) plant.step(free, hand, 1e-3);
  DOUBLES_EQUAL(1.0 / 5.0, plant.velocity_mps(0), 1e-6);
  DOUBLES_EQUAL(10.0 / 5.0, plant.velocity_mps(1), 1e-6);
  // Disabled bridges give no force: the duty alone does nothing.
  MassDamperPlant idle;
  Actuation off = free;
  off.enabled = false;
  const double none[3] = {0, 0, 0};
  for (int k = 0; k < 100; ++k) idle.step(off, none, 1e-3);
  DOUBLES_EQUAL(0.0, idle.position_m(1), 0.0);
  // The brake stops the axis within a few steps and holds it against 20 N.
  Actuation braked = free;
  braked.brake = true;
  braked.enabled = false;
  const double push[3] = {20.0, 0.0, 0.0};
  for (int k = 0; k < 50; ++k) plant.step(braked, push, 1e-3);
  const double held_at = plant.position_m(0);
  for (int k = 0; k < 100; ++k) plant.step(braked, push, 1e-3);
  DOUBLES_EQUAL(0.0, plant.velocity_mps(0), 0.0);
  DOUBLES_EQUAL(held_at, plant.position_m(0), 0.0);
}

TEST(SimBoard, testThatTheStageSensorsReadTheLastLinePassedAndTheHandForcePlusBias) {
  SimStage stage;
  stage.motors.set_brake(false);
  stage.set_hand_force_n(-0.5, 0.25, 0.0);
  std::int32_t codes[vf::hal::kMaxForceChannels] = {};
  LONGS_EQUAL(vf::hal::kForceOk, stage.force.read(codes));
  LONGS_EQUAL(37 - 500, codes[0]);  // 1 mN per code, 37 codes of bias
  LONGS_EQUAL(37 + 250, codes[1]);
  LONGS_EQUAL(37, codes[5]);
  LONGS_EQUAL(6, stage.force.channel_count());
  for (int k = 0; k < 200; ++k) stage.advance(1e-3);
  CHECK_TRUE(stage.position_m(0) < -1e-5);
  std::uint32_t counts[vf::hal::kAxisCount] = {};
  LONGS_EQUAL(vf::hal::kEncoderOk, stage.encoders.read(counts));
  // A negative position is the two's complement of the count below it.
  LONGS_EQUAL(static_cast<std::int64_t>(std::floor(stage.position_m(0) * 1e6)), static_cast<std::int32_t>(counts[0]));
  LONGS_EQUAL(static_cast<std::int64_t>(std::floor(stage.position_m(1) * 1e6)), static_cast<std::int32_t>(counts[1]));
}

TEST(SimBoard, testThatInitializeGivesTheBoardInItsPowerUpState) {
  Board& board = initialize();
  const float duty[3] = {0.5F, 0.5F, 0.5F};
  board.motors.set_enabled(true);
  board.motors.set_brake(false);
  board.motors.write(duty);
  board.clock.set_us(1234);
  board.watchdog.kick();
  Board& again = initialize();
  POINTERS_EQUAL(&board, &again);
  CHECK_FALSE(again.motors.enabled());
  CHECK_TRUE(again.motors.brake());
  DOUBLES_EQUAL(0.0, again.motors.duty(0), 0.0);
  LONGS_EQUAL(0, again.clock.now_us());
  LONGS_EQUAL(0, again.watchdog.kicks());
  const vf::hal::Devices d = again.devices();
  POINTERS_EQUAL(&again.host_link, &d.host_link);
}
