#include "board.hpp"

#include "vf/cortex_m/startup.hpp"

namespace vf::board {
namespace {
Board g_board;
}  // namespace

Board& initialize() {
  g_board.clocks = stm32f4::start_clock_tree();
  g_board.motors.init(g_board.clocks);  // first: the bridges must be off and braked
  g_board.encoders.init();
  g_board.force.init();
  g_board.host_link.init(g_board.clocks.pclk1_hz, kHostLinkBaud);
  g_board.watchdog.init();
  return g_board;
}

}  // namespace vf::board

// STM32F446 external interrupts (RM0390 table 38: 97 vectors). The drivers
// poll their flags once per tick, so every IRQ goes to the default handler.
extern "C" __attribute__((section(".isr_vector.irq"), used)) const VectorHandler vf_irq_vectors[97] = {
#define VF_U vf_unhandled_interrupt
    VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U,
    VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U,
    VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U,
    VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U,
    VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U,
    VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U, VF_U,
    VF_U,
#undef VF_U
};
