#include "vf/safety/link_detector.hpp"

#include "vf/saturating.hpp"

namespace vf::safety {

void LinkDetector::configure(const SafetyConfig& config) {
  config_ = config;
  silence_limit_us_ = microseconds_within(config.host_silence_s);
  reset_history();
}

void LinkDetector::reset_history() {
  link_seen_ = false;
  frame_bucket_ = 0;
}

void LinkDetector::check(std::uint32_t bad, std::uint32_t frames_ok, std::uint64_t now_us, bool driving,
                         FaultLatch& latch) {
  if (!link_seen_) {
    link_seen_ = true;
    last_bad_frames_ = bad;
    last_frames_ok_ = frames_ok;
    last_rx_us_ = now_us;
    last_link_check_us_ = now_us;
    return;
  }
  // An empty bucket stays empty (0 less a leak >= 0, clamped at 0): no leak
  // to compute on the common tick.
  if (frame_bucket_ > 0) {
    frame_bucket_ -= config_.bucket_leak_per_s * seconds_between(last_link_check_us_, now_us);
    if (frame_bucket_ < 0) frame_bucket_ = 0;
  }
  last_link_check_us_ = now_us;
  if (bad > last_bad_frames_) {
    const std::uint32_t fresh = bad - last_bad_frames_;
    saturating_add(bad_frames_, fresh);
    // At most limit + 1 per call: a burst latches, and the bucket stays
    // small enough to drain.
    const Real room = config_.bucket_limit + 1;
    const Real amount = static_cast<Real>(fresh) > room ? room : static_cast<Real>(fresh);
    frame_bucket_ += amount;
    if (frame_bucket_ > config_.bucket_limit) latch.detect(Fault::VisionBadFrames, 0xFF, frame_bucket_);
  }
  last_bad_frames_ = bad;
  if (frames_ok != last_frames_ok_) last_rx_us_ = now_us;
  last_frames_ok_ = frames_ok;
  // In whole microseconds: the same answer as in seconds (microseconds_within).
  if (driving && config_.host_silence_s > 0 && now_us > last_rx_us_ && now_us - last_rx_us_ > silence_limit_us_) {
    latch.detect(Fault::HostSilence, 0xFF, seconds_between(last_rx_us_, now_us));
  }
}

}  // namespace vf::safety
