#pragma once
// The vision detector: tracker measurements before they are used (not
// computable, duplicated, old, capture time backwards, gaps), path points
// against the workspace (a measured point, a task's vertices), and
// staleness: no measurement received for longer than about 3 frames.
#include "vf/safety/fault_latch.hpp"
#include "vf/vision_sample.hpp"

namespace vf::safety {

enum class Admission : std::uint8_t { Admitted, NotComputable, Duplicate, Old, TimeBackwards };

struct VisionCounters {
  std::uint32_t measurements_refused = 0;  // duplicates, old, backwards, non-finite
  std::uint32_t sequence_lost = 0;         // measurement numbers skipped over
};

class VisionDetector {
 public:
  // period_s: the tick's (the servo's).
  void configure(const SafetyConfig& config, Real period_s);
  void reset_history();
  // A measurement before it is used: refused when a field is not
  // computable, it is a duplicate or older than the last, or its capture
  // time went backwards. A gap is admitted and counted.
  Admission admit(const VisionSample& m, std::uint64_t now_us, FaultLatch& latch);
  // A restarted tracker numbers its frames from anywhere: the sequence
  // starts anew (at ClearFault).
  void restart_sequence();
  // True when vision is stale: never received, or older than
  // min(timeout_s, vision_stale_frames intervals). A valid measurement that
  // goes stale latches Fault::VisionStale (only called when vision is used).
  bool check_stale(bool valid, std::uint64_t received_us, std::uint64_t now_us, Real timeout_s, FaultLatch& latch);
  // A path point inside the workspace? Latches Fault::PathInvalid when not.
  bool check_path_point(const Vec3& p_m, FaultLatch& latch) const;
  const VisionCounters& counters() const { return counters_; }

 private:
  bool bucket_add(Real amount);

  SafetyConfig config_;
  Real period_s_ = 0.001F;
  bool vision_was_valid_ = false;
  std::uint64_t last_received_us_ = 0;
  Real interval_s_ = 0;  // running estimate of the frame interval
  bool have_measurement_ = false;
  std::uint32_t last_sequence_ = 0;
  std::uint64_t last_capture_us_ = 0;
  Real sequence_bucket_ = 0;
  std::uint64_t sequence_bucket_us_ = 0;
  VisionCounters counters_;
};

}  // namespace vf::safety
