#pragma once
// NUCLEO-F446RE (STM32F446RE: Cortex-M4F, 180 MHz, 512 KiB flash, 128 KiB
// SRAM) in one header, after modm's board.hpp: clocks, rates, the driver
// objects and initialize(). Pins are in pins.hpp.
#include "drivers.hpp"
#include "stm32f4.hpp"

#include "vf/cortex_m/control_tick.hpp"
#include "vf/hal/hal.hpp"

namespace vf::board {

constexpr std::uint32_t kControlRateHz = 1000;
constexpr std::uint32_t kHostLinkBaud = 921'600;  // the ST-LINK VCP carries it

struct Board {
  stm32f4::Clocks clocks;
  stm32f4::TimerEncoders encoders;
  stm32f4::AdcDmaForce force;
  stm32f4::TimerPwm motors;
  stm32f4::UsartDmaLink host_link;
  stm32f4::IndependentWatchdog watchdog;

  hal::Devices devices() {
    return hal::Devices{encoders, force, motors, host_link, cortex_m::control_tick(), watchdog};
  }
};

// Clock tree first (everything else derives its rates from it), then the
// drivers in their safe state (bridges disabled, brake on), then the
// watchdog. Call first thing in main().
Board& initialize();

}  // namespace vf::board
