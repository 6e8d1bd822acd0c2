#pragma once
// Beyond the paper: using a late vision measurement as if it were
// now.
//
// The paper's controller uses the latest tracker sample as if it were current
// (III-A). The sample was taken at its capture time; since then the tool has
// moved. PositionHistory remembers where the tool was, so a measurement can be
// moved to the present: the path near the measured point is approximated by
// its tangent and curvature (a circle), and the closest point of that local
// path to the tool's *current* position replaces the stale one. Between frames
// the same prediction runs every tick with the newest encoder position. It
// never reaches further along the local path than `max_shift_m`.
//
// CurvatureEstimator estimates the curvature vector k = d(delta_p)/ds of the
// measured path from successive measurements, and curvature feed-forward
// turns the preferred direction ahead by the path's turn over a lead distance
// (|v| times a lead time), so that the direction turns before the error grows
// instead of after it. ("Adding an additional control term related to the
// curvature of the line would improve this", III-D.)
#include "vf/types.hpp"

#include <cstddef>

namespace vf {

// Tool positions with their times, newest last, at least `min_spacing_us`
// apart, in a ring of fixed capacity.
class PositionHistory {
 public:
  static constexpr std::size_t kCapacity = 128;

  explicit PositionHistory(std::uint32_t min_spacing_us = 2000) : min_spacing_us_(min_spacing_us) {}

  void push(std::uint64_t time_us, const Vec3& x);
  void clear() { count_ = 0; }
  std::size_t size() const { return count_; }
  // Position at time_us, interpolated linearly between stored samples; false
  // when time_us is older than the oldest sample or the history is empty.
  // A time after the newest sample gives the newest sample.
  bool at(std::uint64_t time_us, Vec3* x) const;

 private:
  struct Sample {
    std::uint64_t time_us = 0;
    Vec3 x;
  };
  const Sample& sample(std::size_t age) const;  // age 0 = newest

  Sample ring_[kCapacity] = {};
  std::size_t head_ = 0;  // index of the newest sample
  std::size_t count_ = 0;
  std::uint32_t min_spacing_us_;
};

// A measured local path: point, unit tangent and curvature vector
// (orthogonal to the tangent, |k| = 1/R).
struct LocalPath {
  Vec3 point = Vec3::Zero();
  Vec3 tangent = Vec3::Zero();
  Vec3 curvature = Vec3::Zero();  // 1/m
};

struct PredictedReference {
  Vec3 point = Vec3::Zero();    // p(s_hat) for eq. (12)
  Vec3 tangent = Vec3::Zero();  // delta_p for eq. (13)
  Real shift_m = 0;             // arc length moved along the local path
  bool limited = false;         // the shift hit max_shift_m
};

// The closest point of the local path (a circle through `path.point`, or its
// tangent line when the curvature is zero) to the tool at x_now, reached with
// one Newton step from the tangent-line projection; at most max_shift_m along
// the path. Then the tangent there, turned ahead by `lead_m` of arc length
// (curvature feed-forward; 0 turns it off).
PredictedReference predict_reference(const LocalPath& path, const Vec3& x_now, Real max_shift_m,
                                     Real lead_m);

// Curvature vector from successive measurements: (t2 - t1) / |p2 - p1|,
// low-pass filtered, clamped to |k| <= max_curvature, and kept orthogonal to
// the newest tangent. Measurements closer than min_baseline_m along the path
// are merged until the baseline is long enough to be trusted.
class CurvatureEstimator {
 public:
  CurvatureEstimator(Real min_baseline_m = 0.5e-3F, Real max_curvature_per_m = 500.0F,
                     Real smoothing = 0.5F)
      : min_baseline_m_(min_baseline_m), max_curvature_(max_curvature_per_m), smoothing_(smoothing) {}

  void update(const Vec3& point, const Vec3& unit_tangent);
  void reset() { has_anchor_ = false; curvature_ = Vec3::Zero(); }
  const Vec3& curvature() const { return curvature_; }

 private:
  Real min_baseline_m_;
  Real max_curvature_;
  Real smoothing_;  // weight of the new estimate, (0, 1]
  bool has_anchor_ = false;
  Vec3 anchor_point_ = Vec3::Zero();
  Vec3 anchor_tangent_ = Vec3::Zero();
  Vec3 curvature_ = Vec3::Zero();
};

}  // namespace vf
