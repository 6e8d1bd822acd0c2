#include "vf/curvature_speed.hpp"

#include <cmath>

namespace vf {

Real curvature_speed_limit(Real curvature_per_m, Real lateral_accel_mps2) {
  if (!(lateral_accel_mps2 > Real(0)) || !(curvature_per_m > Real(0)) || !is_finite(curvature_per_m))
    return kInfinity;
  return std::sqrt(lateral_accel_mps2 / curvature_per_m);
}

Real vertex_curvature(const Path& path, std::size_t i) {
  if (i == 0 || i + 1 >= path.size()) return 0;
  const Real l_in = path.arc_length(i) - path.arc_length(i - 1);
  const Real l_out = path.arc_length(i + 1) - path.arc_length(i);
  if (!(l_in > Real(0)) || !(l_out > Real(0))) return 0;
  const Vec3 t_in = (path.vertex(i) - path.vertex(i - 1)) / l_in;
  const Vec3 t_out = (path.vertex(i + 1) - path.vertex(i)) / l_out;
  return std::sqrt((t_out - t_in).squaredNorm()) / (Real(0.5) * (l_in + l_out));
}

Real path_curvature_near(const Path& path, std::size_t segment, Real s_m, Real lookahead_m) {
  const std::size_t n = path.size();
  if (n < 3 || segment + 1 >= n) return 0;
  Real k_max = 0;
  // Ahead: vertices segment+1, segment+2, ... while within the look-ahead.
  for (std::size_t j = 0; j < kMaxCurvatureVertices; ++j) {
    const std::size_t i = segment + 1 + j;
    if (i + 1 >= n || path.arc_length(i) - s_m > lookahead_m) break;
    const Real k = vertex_curvature(path, i);
    if (k > k_max) k_max = k;
  }
  // Behind: vertices segment, segment-1, ...
  for (std::size_t j = 0; j < kMaxCurvatureVertices && j <= segment; ++j) {
    const std::size_t i = segment - j;
    if (i == 0 || s_m - path.arc_length(i) > lookahead_m) break;
    const Real k = vertex_curvature(path, i);
    if (k > k_max) k_max = k;
  }
  return k_max;
}

Vec3 cap_speed(const Vec3& v, Real v_limit, bool* capped) {
  if (!is_finite(v_limit)) return v;
  const Real speed = std::sqrt(v.squaredNorm());
  if (!(speed > v_limit)) return v;
  if (capped != nullptr) *capped = true;
  return v * (v_limit / speed);
}

}  // namespace vf
