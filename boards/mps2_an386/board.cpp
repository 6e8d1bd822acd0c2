#include "board.hpp"

#include "vf/cortex_m/registers.hpp"
#include "vf/cortex_m/startup.hpp"

namespace vf::board {
namespace {

constexpr std::uint32_t kUartIrqMask = 0x3FU | (1U << 12);  // UART0-2 RX/TX, combined overrun

Board g_board;
mps2::CmsdkUart& g_uart0 = g_board.host_link;
mps2::CmsdkUart& g_uart1 = g_board.hil_link;

}  // namespace

void start_watchdog(std::uint32_t timeout_clocks) { g_board.watchdog.init(timeout_clocks); }

Board& initialize() {
  g_uart0.init(kPeripheralClockHz, kLinkBaud);
  g_uart1.init(kPeripheralClockHz, kLinkBaud);
  return g_board;
}

void start_control_tick(TickFunction tick, void* context) {
  cortex_m::control_tick().start(kCoreClockHz, kControlRateHz, tick, context);
}

cortex_m::ControlTick& control_tick() { return cortex_m::control_tick(); }

void enable_link_wakeup() {
  g_uart0.clear_interrupts();
  g_uart1.clear_interrupts();
  g_uart0.enable_rx_interrupt();
  g_uart1.enable_rx_interrupt();
  cortex_m::reg32(cortex_m::kNvicIser) = kUartIrqMask;
}

void sleep_until_link_input() {
  // With interrupts masked, a byte that arrives between the check and the
  // WFI still wakes it (a pending interrupt ends WFI whatever PRIMASK), so
  // no wake-up is lost; the handler runs once they are unmasked.
  __asm__ volatile("cpsid i" ::: "memory");
  if (!g_uart0.rx_ready() && !g_uart1.rx_ready()) __asm__ volatile("dsb\n\twfi" ::: "memory");
  __asm__ volatile("cpsie i\n\tisb" ::: "memory");
}

}  // namespace vf::board

// The link UARTs' interrupts only wake the core from WFI
// (sleep_until_link_input): acknowledge them, the drivers poll.
extern "C" void vf_uart_interrupt() {
  vf::board::g_uart0.clear_interrupts();
  vf::board::g_uart1.clear_interrupts();
}

// The AN386 external interrupts: 0-5 UART0-2 RX/TX, 12 the UARTs' combined
// overrun (QEMU hw/arm/mps2.c); the rest go to the default handler.
extern "C" __attribute__((section(".isr_vector.irq"), used)) const VectorHandler
    vf_irq_vectors[32] = {
        vf_uart_interrupt,      vf_uart_interrupt,      vf_uart_interrupt,      vf_uart_interrupt,
        vf_uart_interrupt,      vf_uart_interrupt,      vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
        vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt, vf_unhandled_interrupt,
};
