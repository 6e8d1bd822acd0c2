#pragma once
// The MPS2 AN386 board (QEMU mps2-an386) in one header, after modm's
// board.hpp: clock, memory-mapped addresses, the control tick, the links.
#include "cmsdk_uart.hpp"
#include "cmsdk_watchdog.hpp"

#include "vf/cortex_m/control_tick.hpp"

#include <cstdint>

namespace vf::board {

constexpr std::uint32_t kCoreClockHz = 25'000'000;  // SysTick counts this (toolchain-notes)
constexpr std::uint32_t kPeripheralClockHz = kCoreClockHz;
constexpr std::uint32_t kControlRateHz = 1000;
constexpr std::uint32_t kLinkBaud = 115'200;  // QEMU ignores it; a real MPS2 would not

constexpr std::uintptr_t kUart0Base = 0x40004000U;  // host link (the protocol)
constexpr std::uintptr_t kUart1Base = 0x40005000U;  // HIL link (encoders, force, PWM)
constexpr std::uintptr_t kWatchdogBase = 0x40008000U;
constexpr std::uint32_t kWatchdogTimeoutClocks = kPeripheralClockHz / 20U;  // 50 ms

// The board's driver objects (the control tick, also its hal::Clock, is
// control_tick()).
struct Board {
  mps2::CmsdkUart host_link{kUart0Base};  // the protocol
  mps2::CmsdkUart hil_link{kUart1Base};   // encoders, force, PWM of a simulated world
  // Started by start_watchdog(), not by initialize(): a test image that
  // stops ticking must be able to finish without being reset.
  mps2::CmsdkWatchdog watchdog;
};
void start_watchdog(std::uint32_t timeout_clocks = kWatchdogTimeoutClocks);

// The control tick: SysTick calls `tick(context)` kControlRateHz times a
// second from its interrupt; it is also the board's hal::Clock.
using TickFunction = cortex_m::ControlTick::Function;
void start_control_tick(TickFunction tick, void* context);
cortex_m::ControlTick& control_tick();

// Lets a received byte on either link wake the core (their RX interrupts),
// and sleeps until one is there or another interrupt (SysTick) comes.
void enable_link_wakeup();
void sleep_until_link_input();

// Brings up the UARTs. Call first thing in main().
Board& initialize();

}  // namespace vf::board
