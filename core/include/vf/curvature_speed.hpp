#pragma once
// Slowing for curvature: a tool that follows a path at speed v around a bend
// of curvature k accelerates sideways at v^2 k. A lateral-acceleration limit
// a_lat therefore caps the speed at v_k = sqrt(a_lat / k) (eq. (32)'s clamp,
// with v_max replaced by the smaller of v_max and v_k). On a stored path the
// curvature is the largest discrete curvature of the vertices within a look-
// ahead arc length of s_hat (either way along the path, so the cap holds
// before a bend is reached, whichever way the tool travels); on the vision
// path it is the measured one (vf::CurvatureEstimator). The look-ahead covers
// the stopping distance v^2 / (2 a_lat) at the speed allowed before the bend.
// a_lat = 0 turns the cap off.
#include "vf/path.hpp"

namespace vf {

struct CurvatureSpeedConfig {
  Real lateral_accel_mps2 = 0;  // a_lat, m/s^2; 0: off
  Real lookahead_m = 2e-3F;     // arc length searched ahead and behind s_hat
};

// At most this many vertices are examined each way per tick.
constexpr std::size_t kMaxCurvatureVertices = 64;

// sqrt(a_lat / k); infinity when the cap is off or k <= 0.
Real curvature_speed_limit(Real curvature_per_m, Real lateral_accel_mps2);

// Discrete curvature at interior vertex i: |t_out - t_in| over the mean of
// the two segment lengths (2 sin(theta/2) / l: the curvature of the circle
// through a regular polygon's vertices for small theta). 0 at the ends.
Real vertex_curvature(const Path& path, std::size_t i);

// The largest vertex curvature within lookahead_m of s_m, starting from the
// closest point's segment; at most kMaxCurvatureVertices each way.
Real path_curvature_near(const Path& path, std::size_t segment, Real s_m, Real lookahead_m);

// v with its norm capped at v_limit (direction kept).
Vec3 cap_speed(const Vec3& v, Real v_limit, bool* capped);

}  // namespace vf
