#include "vf/safety/device_detector.hpp"

#include "vf/hal/encoders.hpp"
#include "vf/hal/force_adc.hpp"
#include "vf/saturating.hpp"

namespace vf::safety {

void DeviceDetector::configure(const SafetyConfig& config, Real period_s) {
  config_ = config;
  period_s_ = period_s;
  stuck_limit_ticks_ = config.force_stuck_s > 0 ? ticks_in(config.force_stuck_s, period_s, 2) : 0;
  overrun_limit_us_ = microseconds_within(config.overrun_factor * period_s);
  // check_devices' rails, strictly inside: rail_low < code < rail_high.
  const std::int64_t low = static_cast<std::int64_t>(config.force_code_min) + config.force_rail_margin_codes + 1;
  const std::int64_t high = static_cast<std::int64_t>(config.force_code_max) - config.force_rail_margin_codes - 1;
  const std::int64_t fine_min = low > config.force_code_min ? low : config.force_code_min;
  const std::int64_t fine_max = high < config.force_code_max ? high : config.force_code_max;
  // Both lie within [force_code_min, force_code_max], so within int32.
  fine_code_min_ = fine_min <= fine_max ? static_cast<std::int32_t>(fine_min) : 1;
  fine_code_max_ = fine_min <= fine_max ? static_cast<std::int32_t>(fine_max) : 0;
  reset_history();
}

void DeviceDetector::reset_history() {
  have_tick_time_ = false;
  late_ticks_ = 0;
  worst_interval_us_ = 0;
  have_codes_ = false;
  stuck_ticks_ = 0;
}

void DeviceDetector::check_timing(std::uint64_t now_us, bool driving, FaultLatch& latch) {
  if (have_tick_time_) {
    if (now_us < last_tick_us_) {
      latch.detect(Fault::ClockBackwards, 0xFF, static_cast<float>(last_tick_us_ - now_us));
    } else {
      // In whole microseconds: the same answers as in seconds
      // (microseconds_within), without a conversion per tick.
      const std::uint64_t dt_us = now_us - last_tick_us_;
      if (dt_us > worst_interval_us_) worst_interval_us_ = dt_us;
      if (dt_us > overrun_limit_us_) {
        saturating_add(late_ticks_);
        if (driving) latch.detect(Fault::LoopOverrun, 0xFF, seconds_between(last_tick_us_, now_us));
      }
    }
  }
  last_tick_us_ = now_us;
  have_tick_time_ = true;
  if (!driving) stuck_ticks_ = 0;
}

void DeviceDetector::check_code(std::int32_t code, std::uint8_t channel, FaultLatch& latch) const {
  if (code < config_.force_code_min || code > config_.force_code_max) {
    latch.detect(Fault::ForceOutOfRange, channel, static_cast<float>(code));
    return;
  }
  const std::int64_t rail_low = static_cast<std::int64_t>(config_.force_code_min) + config_.force_rail_margin_codes;
  const std::int64_t rail_high = static_cast<std::int64_t>(config_.force_code_max) - config_.force_rail_margin_codes;
  if (code <= rail_low || code >= rail_high) latch.detect(Fault::ForceSaturated, channel, static_cast<float>(code));
}

void DeviceDetector::check_devices(std::uint8_t encoder_status, const std::int32_t (&codes)[hal::kMaxForceChannels],
                                   std::uint8_t force_channels, std::uint8_t force_status, bool driving,
                                   FaultLatch& latch) {
  if ((encoder_status & (hal::kEncoderFault | hal::kEncoderTimeout)) != 0) {
    latch.detect(Fault::Encoder, 0xFF, static_cast<float>(encoder_status));
  }
  if ((force_status & hal::kForceSaturated) != 0) latch.detect(Fault::ForceSaturated, 0xFF, 0);
  if ((force_status & hal::kForceTimeout) != 0) latch.detect(Fault::ForceTimeout, 0xFF, 0);
  const std::size_t channels = force_channels < hal::kMaxForceChannels ? force_channels : hal::kMaxForceChannels;
  // The range in locals (the stores to last_codes_ would reload members).
  // One pass compares and keeps the codes; a code outside the fine range
  // (rare) is classified in a second pass, in channel order.
  const std::int32_t fine_min = fine_code_min_;
  const std::int32_t fine_max = fine_code_max_;
  bool same = have_codes_;
  bool coarse = false;
  // bound: kMaxForceChannels (clamped above)
  for (std::size_t ch = 0; ch < channels; ++ch) {
    const std::int32_t code = codes[ch];
    if (code < fine_min || code > fine_max) coarse = true;
    if (code != last_codes_[ch]) same = false;
    last_codes_[ch] = code;
  }
  if (coarse) {
    // bound: kMaxForceChannels (clamped above)
    for (std::size_t ch = 0; ch < channels; ++ch) {
      const std::int32_t code = codes[ch];
      if (code < fine_min || code > fine_max) check_code(code, static_cast<std::uint8_t>(ch), latch);
    }
  }
  have_codes_ = true;
  if (stuck_limit_ticks_ == 0 || !driving) return;
  stuck_ticks_ = same ? stuck_ticks_ + (stuck_ticks_ < stuck_limit_ticks_ ? 1U : 0U) : 0U;
  if (stuck_ticks_ >= stuck_limit_ticks_) {
    latch.detect(Fault::ForceStale, 0xFF, static_cast<float>(stuck_ticks_) * period_s_);
  }
}

}  // namespace vf::safety
