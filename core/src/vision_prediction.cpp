#include "vf/vision_prediction.hpp"

#include "vf/admittance.hpp"

#include <cmath>

namespace vf {

const PositionHistory::Sample& PositionHistory::sample(std::size_t age) const {
  return ring_[(head_ + kCapacity - age) % kCapacity];
}

void PositionHistory::push(std::uint64_t time_us, const Vec3& x) {
  if (!is_finite(x)) return;
  if (count_ > 0 && time_us < sample(0).time_us) count_ = 0;  // time went backwards
  // The newest sample is provisional while it is closer than the spacing to
  // the one before it: it is overwritten, so the history always ends at the
  // latest position and its other samples stay min_spacing_us apart.
  if (count_ >= 2 && time_us - sample(1).time_us < min_spacing_us_) {
    ring_[head_] = {time_us, x};
    return;
  }
  head_ = (head_ + 1) % kCapacity;
  ring_[head_] = {time_us, x};
  if (count_ < kCapacity) ++count_;
}

bool PositionHistory::at(std::uint64_t time_us, Vec3* x) const {
  if (count_ == 0) return false;
  if (time_us >= sample(0).time_us) {
    *x = sample(0).x;
    return true;
  }
  if (time_us < sample(count_ - 1).time_us) return false;
  // Binary search over ages: sample(lo) is newer than time_us, sample(hi) older or equal.
  std::size_t lo = 0;
  std::size_t hi = count_ - 1;
  // bound: log2(kCapacity) halvings
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (sample(mid).time_us > time_us) lo = mid; else hi = mid;
  }
  const Sample& newer = sample(lo);
  const Sample& older = sample(hi);
  const Real span = static_cast<Real>(newer.time_us - older.time_us);
  const Real w = span > 0 ? static_cast<Real>(time_us - older.time_us) / span : Real(0);
  *x = older.x + w * (newer.x - older.x);
  return true;
}

PredictedReference predict_reference(const LocalPath& path, const Vec3& x_now, Real max_shift_m,
                                     Real lead_m) {
  PredictedReference r;
  const Vec3& t0 = path.tangent;
  const Vec3& k = path.curvature;
  // Tangent-line projection, then one Newton step of d/ds |p(s) - x|^2 on the
  // second-order local path p(s) = p0 + s t0 + s^2/2 k.
  Real s = (x_now - path.point).dot(t0);
  const Vec3 d = path.point + s * t0 + (Real(0.5) * s * s) * k - x_now;
  const Vec3 dp = t0 + s * k;
  const Real grad = d.dot(dp);
  const Real hess = dp.squaredNorm() + d.dot(k);
  if (hess > Real(1e-6)) s -= grad / hess;
  if (s > max_shift_m) {
    s = max_shift_m;
    r.limited = true;
  } else if (s < -max_shift_m) {
    s = -max_shift_m;
    r.limited = true;
  }
  r.shift_m = s;
  r.point = path.point + s * t0 + (Real(0.5) * s * s) * k;
  r.tangent = unit_or_zero(t0 + (s + lead_m) * k);
  if (r.tangent.isZero()) r.tangent = t0;
  return r;
}

void CurvatureEstimator::update(const Vec3& point, const Vec3& unit_tangent) {
  if (!is_finite(point) || !is_finite(unit_tangent)) return;
  if (!has_anchor_) {
    anchor_point_ = point;
    anchor_tangent_ = unit_tangent;
    has_anchor_ = true;
    return;
  }
  const Real baseline = std::sqrt((point - anchor_point_).squaredNorm());
  if (baseline < min_baseline_m_) return;  // merge: wait for a longer baseline
  // The tracker's tangent has no orientation of its own; align it with the
  // previous one before differencing.
  const Vec3 t = unit_tangent.dot(anchor_tangent_) < 0 ? Vec3(-unit_tangent) : unit_tangent;
  Vec3 k = (t - anchor_tangent_) / baseline;
  k -= t * t.dot(k);  // curvature is normal to the tangent
  const Real magnitude = std::sqrt(k.squaredNorm());
  if (magnitude > max_curvature_) k *= max_curvature_ / magnitude;
  curvature_ = curvature_ + smoothing_ * (k - curvature_);
  curvature_ -= t * t.dot(curvature_);
  anchor_point_ = point;
  anchor_tangent_ = t;
}

}  // namespace vf
