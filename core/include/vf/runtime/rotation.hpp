#pragma once
// Checks of configured rotation matrices (sensor and camera mounting).
#include "vf/types.hpp"

#include <cmath>

namespace vf::runtime {

// R'R = I within `tolerance` (entry-wise) and det R = +1: a proper rotation.
inline bool is_rotation(const Mat3& r, Real tolerance = 1e-4F) {
  for (int i = 0; i < 9; ++i) {
    if (!is_finite(r(i))) return false;
  }
  // (R'R)_ij - delta_ij entry by entry: as loops, a fraction of the flash
  // an unrolled matrix product takes on the firmware.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Real product = r(0, i) * r(0, j) + r(1, i) * r(1, j) + r(2, i) * r(2, j);
      if (!(std::fabs(product - (i == j ? Real(1) : Real(0))) <= tolerance)) return false;
    }
  }
  const Real det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) -
                   r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0)) +
                   r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
  return det > 0;
}

}  // namespace vf::runtime
