#include "board.hpp"

#include "vf/cortex_m/registers.hpp"
#include "vf/cortex_m/startup.hpp"

namespace vf::board {
namespace {

mps2::CmsdkUart g_uart0(kUart0Base);
mps2::CmsdkUart g_uart1(kUart1Base);
mps2::CmsdkWatchdog g_watchdog;

}  // namespace

mps2::CmsdkUart& host_link() { return g_uart0; }
mps2::CmsdkUart& hil_link() { return g_uart1; }
mps2::CmsdkWatchdog& watchdog() { return g_watchdog; }
void start_watchdog(std::uint32_t timeout_clocks) { g_watchdog.init(timeout_clocks); }

void initialize() {
  g_uart0.init(kPeripheralClockHz, kLinkBaud);
  g_uart1.init(kPeripheralClockHz, kLinkBaud);
}

void start_control_tick(TickFunction tick, void* context) {
  cortex_m::control_tick().start(kCoreClockHz, kControlRateHz, tick, context);
}

cortex_m::ControlTick& control_tick() { return cortex_m::control_tick(); }

}  // namespace vf::board

// The AN386 external interrupts (UARTs, timers, ...). The drivers poll, so
// all of them go to the default handler for now.
extern "C" __attribute__((section(".isr_vector.irq"), used)) const VectorHandler
    vf_irq_vectors[32] = {
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
};
