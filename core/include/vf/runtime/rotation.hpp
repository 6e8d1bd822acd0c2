#pragma once
// Checks of configured rotation matrices (sensor and camera mounting).
#include "vf/types.hpp"

namespace vf::runtime {

// R'R = I within `tolerance` (entry-wise) and det R = +1: a proper rotation.
inline bool is_rotation(const Mat3& r, Real tolerance = 1e-4F) {
  for (int i = 0; i < 9; ++i) {
    if (!is_finite(r(i))) return false;
  }
  const Mat3 residual = r.transpose() * r - Mat3::Identity();
  const Real det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) -
                   r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0)) +
                   r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
  return residual.cwiseAbs().maxCoeff() <= tolerance && det > 0;
}

}  // namespace vf::runtime
