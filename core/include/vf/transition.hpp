#pragma once
// The shaped admittance of the switching band of tubes (eq. (19)) and cones
// (eq. (28)):  c~ = c_tau - (depth / epsilon)^n (c_tau - 1),
// where depth is how far inside the wall the tool is (0 at the wall, epsilon
// at the inner edge of the band). It equals c_tau at the wall and 1 at depth
// epsilon, so the admittance is continuous in magnitude across the wall.
#include "vf/types.hpp"

namespace vf {

// The shape exponent n is an integer in [1, kMaxShapeExponent]: x^n is then a
// bounded product, the same bits on every FPU, where std::pow would differ
// between C libraries (docs/fixture-format.md).
constexpr int kMaxShapeExponent = 16;

// x^n for 1 <= n <= kMaxShapeExponent by repeated multiplication; n is
// clamped into that range.
Real integer_power(Real x, int n);

// c~ for depth in [0, epsilon] (clamped into it).
Real shaped_gain(Real c_tau, Real depth_m, Real epsilon_m, int n);

}  // namespace vf
