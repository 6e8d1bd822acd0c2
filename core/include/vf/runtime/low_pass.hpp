#pragma once
// First-order low-pass filter, y += alpha (x - y).
#include "vf/types.hpp"

namespace vf::runtime {

constexpr Real kTwoPi = 6.28318530717958647692F;

// alpha of the backward-Euler discretisation of 1 / (1 + s / omega):
// alpha = omega T / (1 + omega T). Only + * / are used, so the value has the
// same bits on every IEEE-754 target (exp() from two libms need not). A
// corner at or above the Nyquist frequency, or not finite, means no
// filtering (alpha = 1).
Real low_pass_alpha(Real cutoff_hz, Real period_s);

class LowPass3 {
 public:
  void set_alpha(Real alpha) { alpha_ = alpha; }
  void reset(const Vec3& y) { y_ = y; }
  const Vec3& update(const Vec3& x) {
    y_ += alpha_ * (x - y_);
    return y_;
  }
  const Vec3& value() const { return y_; }

 private:
  Real alpha_ = 1;
  Vec3 y_ = Vec3::Zero();
};

}  // namespace vf::runtime
