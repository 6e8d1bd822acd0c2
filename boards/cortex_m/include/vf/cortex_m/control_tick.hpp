#pragma once
// The control tick from SysTick, and the monotonic clock it keeps (a
// hal::Clock): SysTick interrupts rate_hz times a second and calls the
// registered tick function from its handler. Shared by the Cortex-M boards.
#include "vf/hal/clock.hpp"

#include <cstdint>

namespace vf::cortex_m {

class ControlTick final : public hal::Clock {
 public:
  using Function = void (*)(void* context);

  // SysTick on the processor clock; `core_clock_hz / rate_hz` must fit in
  // 24 bits (>= 1 Hz at 16 MHz, >= 11 Hz at 180 MHz).
  void start(std::uint32_t core_clock_hz, std::uint32_t rate_hz, Function tick, void* context);
  void stop();
  std::uint32_t ticks() const { return static_cast<std::uint32_t>(ticks_); }
  // Microseconds since start(): whole ticks plus the elapsed part of this one.
  std::uint64_t now_us() const override;

  // Called by SysTick_Handler.
  void on_interrupt();

 private:
  Function tick_ = nullptr;
  void* context_ = nullptr;
  std::uint32_t reload_ = 1;
  std::uint32_t clocks_per_us_ = 1;
  std::uint32_t period_us_ = 1000;
  volatile std::uint64_t ticks_ = 0;
};

// The one SysTick of the core.
ControlTick& control_tick();

}  // namespace vf::cortex_m
