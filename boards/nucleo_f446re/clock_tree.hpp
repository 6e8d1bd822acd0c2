#pragma once
// The STM32F446 clock tree at full speed (RM0390 6.2): 180 MHz SYSCLK from the
// PLL, fed by the ST-LINK's 8 MHz MCO (HSE bypass) or, if that never starts,
// the internal 16 MHz HSI; voltage scale 1 with over-drive; 5 flash wait
// states; APB1 = 45 MHz, APB2 = 90 MHz (timers on both run at 2x PCLK).
// Every ready-flag poll is bounded, so a missing clock (or an emulator
// without an RCC model) leaves the MCU on HSI instead of hanging, and the
// result says which clocks are actually in effect.
#include <cstdint>

namespace vf::stm32f4 {

// Zero until start_clock_tree() has run (so that a static Board is in .bss,
// not .data).
struct Clocks {
  std::uint32_t sysclk_hz = 0;
  std::uint32_t pclk1_hz = 0;
  std::uint32_t pclk2_hz = 0;
  std::uint32_t tim_apb1_hz = 0;
  std::uint32_t tim_apb2_hz = 0;
  bool hse = false;          // the PLL runs from HSE (else from HSI)
  bool full_speed = false;   // SYSCLK is the 180 MHz PLL output
};

constexpr std::uint32_t kHsiHz = 16'000'000;  // SYSCLK after reset, all buses undivided
constexpr std::uint32_t kFullSpeedHz = 180'000'000;

Clocks start_clock_tree();

}  // namespace vf::stm32f4
