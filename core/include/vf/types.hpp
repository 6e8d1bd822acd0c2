#pragma once
// Scalar and fixed-size vector types of the core. The target FPU is single
// precision, so the core computes in float throughout.
#include <Eigen/Core>

#include <cstdint>
#include <limits>

namespace vf {

using Real = float;
using Vec3 = Eigen::Matrix<Real, 3, 1>;
using Mat3 = Eigen::Matrix<Real, 3, 3>;
using Mat32 = Eigen::Matrix<Real, 3, 2>;

constexpr Real kInfinity = std::numeric_limits<Real>::infinity();

// Below this norm a reference direction is taken to have "no length"
// (paper-notes, degenerate-direction rule). Float positions of a 0.1 m
// workspace have a spacing of about 7e-9 m, so any real offset exceeds it.
constexpr Real kDegenerateNorm = 1e-12F;

inline bool is_finite(Real x) { return (x - x) == (x - x); }
inline bool is_finite(const Vec3& v) { return is_finite(v.x()) && is_finite(v.y()) && is_finite(v.z()); }

inline Real signum(Real x) { return x > Real(0) ? Real(1) : (x < Real(0) ? Real(-1) : Real(0)); }

}  // namespace vf
