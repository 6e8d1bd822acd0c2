// nucleo_f446re-hil.elf: the firmware's runtime with its encoders, force ADC
// and motors on the HIL link (USART1, PA9/PA10, docs/hil.md) instead of the
// board's own; the host link stays on USART2 (the ST-LINK VCP).
//   vfsim hil SCENARIO --target /dev/ttyUSB0 --host-link /dev/ttyACM0 --baud 921600
// The board's real drivers are brought up as usual and left in their safe
// state: bridges disabled and braked, whatever the HIL session does.
#include "board.hpp"

#include "vf/hil/server.hpp"

namespace {

constexpr std::uint32_t kHilBaud = 921'600;

// A wait is the firmware alive and waiting for the world: kick the
// watchdog (50 ms, which a lock-step world must answer within) and poll on.
class NucleoPlatform final : public vf::hil::Platform {
 public:
  explicit NucleoPlatform(vf::hal::Watchdog& watchdog) : watchdog_(watchdog) {}
  void wait_for_input(std::uint32_t) override { watchdog_.kick(); }

 private:
  vf::hal::Watchdog& watchdog_;
};

vf::PathBuffer<vf::kDefaultPathCapacity> g_path;
vf::ClosestPointTrackerBuffer<vf::kDefaultPathCapacity> g_tracker;
vf::stm32f4::PolledUsartLink g_hil_link;

}  // namespace

int main() {
  vf::board::Board& board = vf::board::initialize();
  g_hil_link.init(board.clocks.pclk2_hz, kHilBaud);
  // SysTick keeps the clock for the server's time-outs; the ticks come from
  // the world (lock-step) or from the server's own schedule.
  vf::cortex_m::control_tick().start(board.clocks.sysclk_hz, vf::board::kControlRateHz, nullptr, nullptr);
  vf::cortex_m::enable_interrupts();
  static NucleoPlatform platform(board.watchdog);
  static vf::hil::Server server(vf::hil::Board{board.host_link, g_hil_link, vf::cortex_m::control_tick(),
                                               board.watchdog, g_path, g_tracker, platform});
  server.run();
  for (;;) vf::cortex_m::wait_for_interrupt();
}
