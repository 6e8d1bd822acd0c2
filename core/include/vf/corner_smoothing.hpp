#pragma once
// Local C1 smoothing of a polyline's corners (II-B3: "smoothing to create
// local C(1) continuity of the paths at the point of connection").
//
// Method: at each interior vertex V where the path turns by theta, the corner
// is replaced by the circular arc of radius R tangent to both segments. The
// tangent points lie at d = R tan(theta/2) from V along each segment, the arc
// centre at T1 + R n (n in the corner's plane, normal to the incoming
// segment, toward the turn). If d would exceed half of either adjacent
// segment, d is clamped there and the radius shrinks to d / tan(theta/2), so
// neighbouring arcs never overlap. The arc is stored as chords (a Path is a
// polyline): it is halved until its sagitta R (1 - cos(phi/2)) is within
// `chord_tolerance_m`, at most 2^kMaxArcHalvings chords. The chords' tangent
// then turns by phi = theta / 2^k at each arc vertex instead of theta at V: the
// tangent is continuous up to phi, and the polyline is within the tolerance of
// the C1 arc. Everything is algebraic (half-angle formulas, one rotation
// recurrence): no transcendental function.
// Straight-through vertices (theta ~ 0) are kept; a full reversal (theta ~ pi)
// has no arc and is kept as a corner.
#include "vf/path.hpp"

namespace vf {

constexpr int kMaxArcHalvings = 6;  // at most 64 chords per corner

struct CornerRounding {
  Real radius_m = 0.002F;
  Real chord_tolerance_m = 1e-6F;
};

enum class RoundingResult : std::uint8_t { Ok, Full, BadInput };

// Writes the rounded copy of `in` into `out` (cleared first). Full when `out`
// has no room; BadInput for a radius or tolerance that is not > 0 and finite.
RoundingResult round_corners(const Path& in, const CornerRounding& rounding, Path& out);

}  // namespace vf
