#include "vf/safety/vision_detector.hpp"

#include "vf/saturating.hpp"

namespace vf::safety {
namespace {

constexpr std::uint32_t kHalfSequenceSpace = 0x80000000U;

bool check_float(Real v, std::uint8_t where, FaultLatch& latch) {
  if (is_computable(v)) return true;
  latch.detect(Fault::NonFinite, where, v);
  return false;
}

}  // namespace

void VisionDetector::configure(const SafetyConfig& config, Real period_s) {
  config_ = config;
  period_s_ = period_s;
  reset_history();
}

void VisionDetector::reset_history() {
  vision_was_valid_ = false;
  interval_s_ = 0;
  have_measurement_ = false;
  sequence_bucket_ = 0;
}

void VisionDetector::restart_sequence() {
  have_measurement_ = false;
  sequence_bucket_ = 0;
}

bool VisionDetector::bucket_add(Real amount) {
  sequence_bucket_ += amount;
  return sequence_bucket_ > config_.bucket_limit;
}

Admission VisionDetector::admit(const VisionSample& m, std::uint64_t now_us, FaultLatch& latch) {
  bool finite = true;
  for (int i = 0; i < 3; ++i) {
    finite = check_float(m.point(i), static_cast<std::uint8_t>(kWhereMeasurement | i), latch) && finite;
    finite = check_float(m.tangent(i), static_cast<std::uint8_t>(kWhereMeasurement | (3 + i)), latch) && finite;
  }
  if (m.has_half_width) finite = check_float(m.half_width, static_cast<std::uint8_t>(kWhereMeasurement | 6), latch) && finite;
  if (!finite) {
    saturating_add(counters_.measurements_refused);
    return Admission::NotComputable;
  }
  if (have_measurement_) {
    sequence_bucket_ -= config_.bucket_leak_per_s * seconds_between(sequence_bucket_us_, now_us);
    if (sequence_bucket_ < 0) sequence_bucket_ = 0;
    sequence_bucket_us_ = now_us;
    const std::uint32_t ahead = m.sequence - last_sequence_;  // modulo 2^32: across the wrap
    if (ahead == 0 || ahead >= kHalfSequenceSpace) {
      // A duplicate (axis 0) or an old measurement (axis 1): never used.
      saturating_add(counters_.measurements_refused);
      if (bucket_add(1)) latch.detect(Fault::VisionSequence, ahead == 0 ? 0 : 1, static_cast<float>(m.sequence));
      return ahead == 0 ? Admission::Duplicate : Admission::Old;
    }
    if (m.capture_time_us < last_capture_us_) {
      saturating_add(counters_.measurements_refused);
      latch.detect(Fault::VisionTimestamp, 0xFF, static_cast<float>(last_capture_us_ - m.capture_time_us));
      return Admission::TimeBackwards;
    }
    if (ahead > 1) {
      // A gap (axis 2): the frames in between were lost. Admitted (it is the
      // newest), counted; a gap longer than the bucket latches at once.
      const std::uint32_t lost = ahead - 1;
      saturating_add(counters_.sequence_lost, lost);
      const Real room = config_.bucket_limit + 1;
      const Real amount = static_cast<Real>(lost) > room ? room : static_cast<Real>(lost);
      if (bucket_add(amount)) latch.detect(Fault::VisionSequence, 2, static_cast<float>(lost));
    }
  } else {
    sequence_bucket_us_ = now_us;
  }
  have_measurement_ = true;
  last_sequence_ = m.sequence;
  last_capture_us_ = m.capture_time_us;
  return Admission::Admitted;
}

bool VisionDetector::check_stale(bool valid, std::uint64_t received_us, std::uint64_t now_us, Real timeout_s,
                                 FaultLatch& latch) {
  if (valid && received_us != last_received_us_) {
    if (vision_was_valid_ && received_us > last_received_us_) {
      // Running estimate of the frame interval. It starts from the longest
      // interval the timeout allows and moves 1/4 of the way per frame, so
      // two frames arriving together cannot make the threshold tiny.
      const Real interval = seconds_between(last_received_us_, received_us);
      const Real frames = static_cast<Real>(config_.vision_stale_frames);
      if (interval_s_ <= 0) interval_s_ = timeout_s / frames;
      interval_s_ += (interval - interval_s_) * Real(0.25);
    }
    last_received_us_ = received_us;
  }
  Real threshold_s = timeout_s;
  const Real frames_s = static_cast<Real>(config_.vision_stale_frames) * interval_s_;
  if (interval_s_ > 0 && frames_s < threshold_s) threshold_s = frames_s;
  if (threshold_s < 2 * period_s_) threshold_s = 2 * period_s_;
  const Real age_s = valid ? seconds_between(received_us, now_us) : Real(0);
  const bool stale = !valid || age_s > threshold_s;
  if (valid) vision_was_valid_ = true;
  if (stale && vision_was_valid_) latch.detect(Fault::VisionStale, 0xFF, age_s);
  return stale;
}

bool VisionDetector::check_path_point(const Vec3& p_m, FaultLatch& latch) const {
  bool finite = true;
  for (int i = 0; i < 3; ++i) finite = check_float(p_m(i), static_cast<std::uint8_t>(kWherePath | i), latch) && finite;
  if (!finite) return false;
  if (in_box(p_m, config_.workspace_min_m, config_.workspace_max_m)) return true;
  for (int i = 0; i < 3; ++i) {
    if (p_m(i) < config_.workspace_min_m(i) || p_m(i) > config_.workspace_max_m(i)) {
      latch.detect(Fault::PathInvalid, static_cast<std::uint8_t>(i), p_m(i));
      break;
    }
  }
  return false;
}

}  // namespace vf::safety
