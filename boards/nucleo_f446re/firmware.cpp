// nucleo_f446re-firmware.elf: the controller on the real board. The runtime
// (host link in, sense, fixture, scaling, servo, PWM, telemetry, watchdog)
// runs from SysTick at 1 kHz; the main loop only sleeps. The path holds the
// default 1,024 vertices (the board's size budget).
#include "board.hpp"

#include "vf/cortex_m/registers.hpp"
#include "vf/link/runtime.hpp"

#include <new>

namespace {

vf::PathBuffer<vf::kDefaultPathCapacity> g_path;
vf::ClosestPointTrackerBuffer<vf::kDefaultPathCapacity> g_tracker;

// The runtime is large (the controller holds whole fixture and task
// configurations): static storage, not the 8 KiB stack.
alignas(vf::runtime::Runtime) unsigned char g_runtime_storage[sizeof(vf::runtime::Runtime)];

void control_tick(void* context) { static_cast<vf::runtime::Runtime*>(context)->tick(); }

}  // namespace

int main() {
  vf::board::Board& board = vf::board::initialize();
  auto* runtime = new (g_runtime_storage) vf::runtime::Runtime(board.devices(), g_path, g_tracker);
  // On the stack (it has room, see the linker script): static storage would
  // keep a second copy of what the controller copies anyway.
  vf::runtime::ControllerConfig config;
  config.rate_hz = static_cast<vf::Real>(vf::board::kControlRateHz);
  // The 12-bit ADC's codes, centred (AdcDmaForce): the supervisor's range.
  config.safety.force_code_min = -2048;
  config.safety.force_code_max = 2047;
  (void)runtime->configure(config);  // the defaults pass check(); the host link reconfigures
  vf::cortex_m::control_tick().start(board.clocks.sysclk_hz, vf::board::kControlRateHz, control_tick, runtime);
  vf::cortex_m::enable_interrupts();
  for (;;) vf::cortex_m::wait_for_interrupt();
}
