#include "vf/runtime/low_pass.hpp"

namespace vf::runtime {

Real low_pass_alpha(Real cutoff_hz, Real period_s) {
  if (!is_finite(cutoff_hz) || !is_finite(period_s) || period_s <= 0) return 1;
  if (cutoff_hz <= 0) return 0;  // a corner at 0 Hz holds the first value
  if (cutoff_hz * period_s >= Real(0.5)) return 1;  // at or beyond Nyquist: no filter
  const Real omega_t = kTwoPi * cutoff_hz * period_s;
  return omega_t / (1 + omega_t);
}

}  // namespace vf::runtime
