#pragma once
// Cortex-M start-up shared by the MCU boards: the core vectors, the reset
// handler (FPU, .data, .bss, static constructors, stack painting), the
// linker-script symbols, and default handlers that halt.
#include <cstddef>
#include <cstdint>

extern "C" {
// Linker-script symbols (cortex_m_sections.ld).
extern std::uint32_t __data_load_start;
extern std::uint32_t __data_start;
extern std::uint32_t __data_end;
extern std::uint32_t __bss_start;
extern std::uint32_t __bss_end;
extern std::uint32_t __stack_limit;
extern std::uint32_t __stack_top;

using VectorHandler = void (*)();

// The core's exception handlers. Boards override the weak defaults by defining
// a function with the same name.
void Reset_Handler();
void NMI_Handler();
void HardFault_Handler();
void MemManage_Handler();
void BusFault_Handler();
void UsageFault_Handler();
void SVC_Handler();
void DebugMon_Handler();
void PendSV_Handler();
void SysTick_Handler();
// Target of every vector a board leaves unassigned: halts in a loop a
// debugger can see (the watchdog, where a board has one, then resets).
void vf_unhandled_interrupt();

// Board hook, run after .data/.bss/FPU and before static constructors
// (clock tree, flash wait states). Weak default does nothing.
void vf_board_early_init();

}

// The image's main(), under another C++ name: ISO C++ forbids calling main,
// but the reset handler has to.
extern "C" int vf_call_main() __asm__("main");

namespace vf::cortex_m {

// Painted into the unused stack at reset, so that the high-water mark can be
// read later (stack_high_water_bytes).
constexpr std::uint32_t kStackPaint = 0xDEADBEEFU;

// Bytes of stack ever used since reset: the distance from the top of the
// stack to the deepest word that no longer holds the paint.
std::size_t stack_high_water_bytes();
// Paints the unused stack again (below the caller's frame), so that the next
// stack_high_water_bytes measures from here on (per benchmark case). Returns
// the stack already in use at the call, bytes.
std::size_t repaint_stack();
// The stack reserved by the linker script, bytes.
std::size_t stack_size_bytes();

}  // namespace vf::cortex_m
