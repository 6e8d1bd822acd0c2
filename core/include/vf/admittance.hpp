#pragma once
// The anisotropic admittance law, eqs. (3)-(6).
#include "vf/types.hpp"

namespace vf {

struct Admittance {
  Real c = 0.005F;     // overall admittance, (m/s)/N
  Real c_tau = 1.0F;   // admittance ratio of the non-preferred directions, [0, 1]
};

// Unit vector along `delta`, computed without overflow or underflow; zero when
// `delta` has (numerically) no length or is not finite.
Vec3 unit_or_zero(const Vec3& delta);

// D of eq. (3) for n = 1. Zero when delta is degenerate (paper-notes).
Mat3 projector(const Vec3& delta);
// D of eq. (3) for n = 2: the orthogonal projector onto span(delta). Equal to
// delta (delta' delta)^-1 delta' when the columns have rank 2; when they do not,
// it projects onto whatever span is left (rank 1 or 0) instead of dividing by a
// vanishing determinant.
Mat3 projector(const Mat32& delta);

// v = c (D + c_tau (I - D)) f, eq. (6), with D given.
Vec3 admittance_velocity(const Admittance& a, const Mat3& D, const Vec3& f);
// The same for n = 1, without forming D: u is the unit direction (or zero when
// degenerate, which gives v = c c_tau f).
Vec3 admittance_velocity_unit(const Admittance& a, const Vec3& u, const Vec3& f);
// The same for n = 1 from the paper's (unnormalised) delta.
Vec3 admittance_velocity(const Admittance& a, const Vec3& delta, const Vec3& f);

}  // namespace vf
