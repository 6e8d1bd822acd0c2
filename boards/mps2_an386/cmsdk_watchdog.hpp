#pragma once
// ARM CMSDK APB watchdog (ARM DDI 0479, 4.7), at 0x40008000 on the AN386:
// LOAD +0x000, CTRL +0x008 (bit 0 interrupt enable, bit 1 reset enable),
// INTCLR +0x00C (any write reloads the counter), LOCK +0xC00 (0x1ACCE551
// unlocks). The counter interrupts at the first timeout and resets at the
// second, so the reset comes after two LOAD periods.
#include "vf/hal/watchdog.hpp"

#include <cstdint>

namespace vf::mps2 {

class CmsdkWatchdog final : public hal::Watchdog {
 public:
  // Starts the watchdog with a timeout of `timeout_clocks` WDOGCLK cycles.
  void init(std::uint32_t timeout_clocks);
  void kick() override;
  // The AN386 has no reset-cause register.
  bool caused_last_reset() const override { return false; }
};

}  // namespace vf::mps2
