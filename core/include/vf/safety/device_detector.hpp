#pragma once
// The device detector: the clock and the tick's timing, the HAL's status
// bits, and the force ADC's codes (at a rail, out of range, frozen).
#include "vf/hal/limits.hpp"
#include "vf/safety/fault_latch.hpp"

namespace vf::safety {

class DeviceDetector {
 public:
  // period_s: the tick's (the servo's).
  void configure(const SafetyConfig& config, Real period_s);
  void reset_history();
  // At the start of a tick: clock backwards, and loop overrun while driving
  // (a tick that starts more than overrun_factor periods after the last).
  void check_timing(std::uint64_t now_us, bool driving, FaultLatch& latch);
  // The HAL status bits, and each force code against the converter's range
  // and rails; frozen codes while driving.
  void check_devices(std::uint8_t encoder_status, const std::int32_t (&codes)[hal::kMaxForceChannels],
                     std::uint8_t force_channels, std::uint8_t force_status, bool driving, FaultLatch& latch);
  // Ticks that started more than overrun_factor periods after the last,
  // driving or not (only while driving do they latch LoopOverrun), and the
  // longest interval between two ticks since the configuration.
  std::uint32_t late_ticks() const { return late_ticks_; }
  Real worst_interval_s() const { return seconds_between(0, worst_interval_us_); }

 private:
  // A code outside [fine_code_min_, fine_code_max_]: out of range, or at a
  // rail (within force_rail_margin_codes of it).
  void check_code(std::int32_t code, std::uint8_t channel, FaultLatch& latch) const;

  SafetyConfig config_;
  Real period_s_ = 0.001F;
  bool have_tick_time_ = false;
  std::uint64_t last_tick_us_ = 0;
  std::uint32_t late_ticks_ = 0;
  std::uint64_t worst_interval_us_ = 0;
  // A longer interval between ticks is late: more than overrun_factor
  // periods (microseconds_within).
  std::uint64_t overrun_limit_us_ = 0;
  bool have_codes_ = false;
  std::int32_t last_codes_[hal::kMaxForceChannels] = {};
  std::uint32_t stuck_ticks_ = 0;
  std::uint32_t stuck_limit_ticks_ = 0;
  // The codes that are in range and off both rails, [min, max] closed (an
  // empty range, min > max, when there are none): the common case, decided
  // with two 32-bit comparisons.
  std::int32_t fine_code_min_ = 1;
  std::int32_t fine_code_max_ = 0;
};

}  // namespace vf::safety
