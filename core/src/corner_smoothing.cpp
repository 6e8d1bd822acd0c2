#include "vf/corner_smoothing.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace vf {
namespace {

// Appends p; a point that repeats the last one (two arcs meeting at a
// segment's midpoint) is skipped, not an error.
bool append_point(Path& out, const Vec3& p) {
  const PathAppend r = out.append(p);
  return r == PathAppend::Ok || r == PathAppend::Duplicate;
}

// The rounded corner at vertex `v` between unit directions d1 (in) and d2
// (out), with at most `max_d` of each segment used. False when `out` is full.
bool append_arc(Path& out, const Vec3& v, const Vec3& d1, const Vec3& d2, Real max_d,
                const CornerRounding& rounding) {
  const Real cos_theta = d1.dot(d2);
  const Real sin_theta = std::sqrt(d1.cross(d2).squaredNorm());
  constexpr Real kStraight = 1e-6F;
  if (!(sin_theta > kStraight)) return append_point(out, v);  // straight on, or a reversal
  const Real tan_half = sin_theta / (Real(1) + cos_theta);
  Real d = rounding.radius_m * tan_half;
  if (d > max_d) d = max_d;
  const Real radius = d / tan_half;
  const Vec3 normal = (d2 - d1 * cos_theta) / sin_theta;  // in the corner plane, toward the turn
  const Vec3 t1 = v - d1 * d;
  const Vec3 t2 = v + d2 * d;
  const Vec3 centre = t1 + normal * radius;
  // Halve the arc until its chords are within the tolerance.
  Real cos_phi = cos_theta;
  int halvings = 0;
  while (halvings < kMaxArcHalvings) {
    const Real cos_half = std::sqrt((Real(1) + cos_phi) / Real(2));
    if (!(radius * (Real(1) - cos_half) > rounding.chord_tolerance_m)) break;
    cos_phi = cos_half;
    ++halvings;
  }
  const Real sin_phi = std::sqrt(std::fmax(Real(0), Real(1) - cos_phi * cos_phi));
  const int chords = 1 << halvings;
  if (!append_point(out, t1)) return false;
  Real c = 1;
  Real s = 0;
  // bound: 1 << kMaxArcHalvings chords
  for (int j = 1; j < chords; ++j) {
    const Real c_next = c * cos_phi - s * sin_phi;
    s = s * cos_phi + c * sin_phi;
    c = c_next;
    if (!append_point(out, centre + radius * (d1 * s - normal * c))) return false;
  }
  return append_point(out, t2);
}

}  // namespace

RoundingResult round_corners(const Path& in, const CornerRounding& rounding, Path& out) {
  out.clear();
  if (!(rounding.radius_m > Real(0)) || !is_finite(rounding.radius_m) ||
      !(rounding.chord_tolerance_m > Real(0)) || !is_finite(rounding.chord_tolerance_m))
    return RoundingResult::BadInput;
  const std::size_t n = in.size();
  if (n == 0) return RoundingResult::Ok;
  if (!append_point(out, in.vertex(0))) return RoundingResult::Full;
  // bound: Capacity of the input PathBuffer; at configuration, not in a tick
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec3 in_step = in.vertex(i) - in.vertex(i - 1);
    const Vec3 out_step = in.vertex(i + 1) - in.vertex(i);
    const Real in_length = in.arc_length(i) - in.arc_length(i - 1);
    const Real out_length = in.arc_length(i + 1) - in.arc_length(i);
    const Real max_d = Real(0.5) * (in_length < out_length ? in_length : out_length);
    if (!append_arc(out, in.vertex(i), in_step / in_length, out_step / out_length, max_d, rounding))
      return RoundingResult::Full;
  }
  if (n > 1 && !append_point(out, in.vertex(n - 1))) return RoundingResult::Full;
  return RoundingResult::Ok;
}

}  // namespace vf
