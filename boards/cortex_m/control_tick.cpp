#include "vf/cortex_m/control_tick.hpp"

#include "vf/cortex_m/registers.hpp"
#include "vf/cortex_m/startup.hpp"

namespace vf::cortex_m {
namespace {
ControlTick g_control_tick;
}  // namespace

ControlTick& control_tick() { return g_control_tick; }

void ControlTick::start(std::uint32_t core_clock_hz, std::uint32_t rate_hz, Function tick, void* context) {
  stop();
  tick_ = tick;
  context_ = context;
  reload_ = core_clock_hz / rate_hz;
  clocks_per_us_ = core_clock_hz / 1'000'000U;
  period_us_ = 1'000'000U / rate_hz;
  ticks_ = 0;
  start_systick(reload_, true);
}

void ControlTick::stop() { reg32(kSysTickCtrl) = 0; }

std::uint64_t ControlTick::now_us() const {
  // Re-read when the interrupt bumped the count in between.
  for (;;) {
    const std::uint64_t before = ticks_;
    const std::uint32_t value = reg32(kSysTickVal);
    if (ticks_ != before) continue;
    const std::uint32_t elapsed_clocks = reload_ - 1U - value;
    return before * period_us_ + elapsed_clocks / clocks_per_us_;
  }
}

void ControlTick::on_interrupt() {
  ticks_ = ticks_ + 1U;
  if (tick_ != nullptr) tick_(context_);
}

}  // namespace vf::cortex_m

extern "C" void SysTick_Handler() { vf::cortex_m::control_tick().on_interrupt(); }
