#pragma once
// The link detector: bad frames from the host (a leaky bucket over the
// decoder's drop count) and host silence (no valid frame for too long while
// driving). It sees counts, not frames.
#include "vf/safety/fault_latch.hpp"

namespace vf::safety {

class LinkDetector {
 public:
  void configure(const SafetyConfig& config);
  void reset_history();
  // Once per tick, with the decoder's totals: frames dropped (bad CRC,
  // version, length, id) and frames decoded.
  void check(std::uint32_t bad_frames, std::uint32_t frames_ok, std::uint64_t now_us, bool driving, FaultLatch& latch);
  // ClearFault empties the bucket.
  void restart() { frame_bucket_ = 0; }
  std::uint32_t bad_frames() const { return bad_frames_; }  // seen since the start

 private:
  SafetyConfig config_;
  // Silence longer than this is host silence (microseconds_within).
  std::uint64_t silence_limit_us_ = 0;
  bool link_seen_ = false;
  std::uint32_t last_bad_frames_ = 0;
  std::uint32_t last_frames_ok_ = 0;
  std::uint64_t last_rx_us_ = 0;
  std::uint64_t last_link_check_us_ = 0;
  Real frame_bucket_ = 0;
  std::uint32_t bad_frames_ = 0;
};

}  // namespace vf::safety
