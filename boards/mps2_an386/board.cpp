#include "board.hpp"

#include "vf/cortex_m/registers.hpp"
#include "vf/cortex_m/startup.hpp"

namespace vf::board {
namespace {

mps2::CmsdkUart g_uart0(kUart0Base);
mps2::CmsdkUart g_uart1(kUart1Base);

TickFunction g_tick = nullptr;
void* g_tick_context = nullptr;
volatile std::uint32_t g_ticks = 0;

}  // namespace

mps2::CmsdkUart& host_link() { return g_uart0; }
mps2::CmsdkUart& hil_link() { return g_uart1; }

void initialize() {
  g_uart0.init(kPeripheralClockHz, kLinkBaud);
  g_uart1.init(kPeripheralClockHz, kLinkBaud);
}

void start_control_tick(TickFunction tick, void* context) {
  g_tick = tick;
  g_tick_context = context;
  g_ticks = 0;
  cortex_m::start_systick(kCoreClockHz / kControlRateHz, true);
}

void stop_control_tick() { cortex_m::reg32(cortex_m::kSysTickCtrl) = 0; }

std::uint32_t control_ticks() { return g_ticks; }

}  // namespace vf::board

extern "C" void SysTick_Handler() {
  if (vf::board::g_tick != nullptr) vf::board::g_tick(vf::board::g_tick_context);
  vf::board::g_ticks = vf::board::g_ticks + 1U;
}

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
