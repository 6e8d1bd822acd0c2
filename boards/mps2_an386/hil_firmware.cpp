// HIL image (mps2_an386-hil.elf): the firmware's runtime with its encoders,
// force ADC and motors on UART1, a simulated world's (vf::hil::Server,
// docs/hil.md), and its host link on UART0 as always. `vfsim hil --target
// qemu` runs it under QEMU with both UARTs on UNIX sockets.
#include "board.hpp"

#include "vf/hil/server.hpp"

namespace {

// A wait is the firmware alive and waiting for the world: it kicks the
// watchdog and sleeps until a byte arrives (or the next SysTick, 1 ms), so
// that it does not poll the UARTs: under QEMU every poll takes the lock
// that the delivery of the next byte needs (docs/hil.md).
class BarePlatform final : public vf::hil::Platform {
 public:
  vf::board::Board* board = nullptr;
  void wait_for_input(std::uint32_t) override {
    board->watchdog.kick();
    vf::board::sleep_until_link_input();
  }
};

vf::PathBuffer<vf::kDefaultPathCapacity> g_path;
vf::ClosestPointTrackerBuffer<vf::kDefaultPathCapacity> g_tracker;
BarePlatform g_platform;

}  // namespace

int main() {
  vf::board::Board& board = vf::board::initialize();
  g_platform.board = &board;
  // SysTick keeps the clock for the server's time-outs; the ticks themselves
  // come from the world (lock-step) or from the server's own schedule.
  vf::board::start_control_tick(nullptr, nullptr);
  // QEMU's watchdog counts host time, and a loaded host can stall QEMU for
  // longer than the robot's 50 ms: a reset in the middle of a session would
  // be a false alarm of the test rig, not of the firmware.
  vf::board::start_watchdog(2U * vf::board::kPeripheralClockHz);
  vf::board::enable_link_wakeup();
  static vf::hil::Server server(vf::hil::Board{board.host_link, board.hil_link, vf::board::control_tick(),
                                               board.watchdog, g_path, g_tracker, g_platform});
  server.run();
  return 0;
}
