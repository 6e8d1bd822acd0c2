#include "vf/path.hpp"

#include <cmath>

namespace vf {

PathAppend Path::append(const Vec3& p) {
  if (!is_finite(p)) return PathAppend::NotFinite;
  if (count_ == capacity_) return PathAppend::Full;
  if (count_ > 0) {
    const Real step = std::sqrt((p - vertices_[count_ - 1]).squaredNorm());
    if (!(step > kDegenerateNorm)) return PathAppend::Duplicate;
    arc_length_m_[count_] = arc_length_m_[count_ - 1] + step;
    if (step > longest_segment_m_) longest_segment_m_ = step;
  } else {
    arc_length_m_[0] = Real(0);
  }
  vertices_[count_] = p;
  ++count_;
  ++revision_;
  if (count_ >= 2) {
    const std::size_t segment = count_ - 2;
    if (segment % kSegmentsPerBlock == 0) blocks_[segment / kSegmentsPerBlock].turn_radius_m = kInfinity;
    update_block(segment / kSegmentsPerBlock);
    if (segment > 0) note_turn(segment);
  }
  return PathAppend::Ok;
}

void Path::clear() {
  count_ = 0;
  longest_segment_m_ = 0;
  ++revision_;
}

void Path::update_block(std::size_t b) {
  const std::size_t first = first_vertex(b);
  const std::size_t last = last_vertex(b);
  Real radius2 = 0;
  // bound: kSegmentsPerBlock
  for (std::size_t i = first + 1; i < last; ++i) {
    const Real d2 = nearest_on_segment(vertices_[first], vertices_[last], vertices_[i]).distance2;
    if (d2 > radius2) radius2 = d2;
  }
  // Segments lie in the convex hull of their vertices, hence in the capsule.
  // The small relative pad covers the rounding of the radius itself.
  blocks_[b].radius_m = std::sqrt(radius2) * Real(1.0001) + Real(1e-9);
}

void Path::note_turn(std::size_t j) {
  const Real before_m = arc_length_m_[j] - arc_length_m_[j - 1];
  const Real after_m = arc_length_m_[j + 1] - arc_length_m_[j];
  const Vec3 turn = (vertices_[j + 1] - vertices_[j]) / after_m - (vertices_[j] - vertices_[j - 1]) / before_m;
  // Rounding leaves each unit direction within a few ulps of 1 of the true
  // one and each length within a few ulps of itself: the pads keep rho_j a
  // lower bound (a straight run reads as about 2^20 segment lengths).
  const Real shorter_m = before_m < after_m ? before_m : after_m;
  const Real rho_m = shorter_m * Real(0.99998474) / (std::sqrt(turn.squaredNorm()) + Real(9.5367432e-7));  // 1 - 2^-16, 2^-20
  // Vertex j closes segment j - 1's block and, at a block's start, opens segment j's.
  PathBlock& closing = blocks_[(j - 1) / kSegmentsPerBlock];
  PathBlock& opening = blocks_[j / kSegmentsPerBlock];
  if (rho_m < closing.turn_radius_m) closing.turn_radius_m = rho_m;
  if (rho_m < opening.turn_radius_m) opening.turn_radius_m = rho_m;
}

Vec3 Path::point_at(Real s_m) const {
  if (count_ == 0) return Vec3::Zero();
  if (!(s_m > Real(0))) return vertices_[0];
  if (s_m >= arc_length_m_[count_ - 1]) return vertices_[count_ - 1];
  // Binary search for the segment holding s.
  std::size_t lo = 0;
  std::size_t hi = count_ - 1;
  // bound: log2(Capacity) halvings
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (arc_length_m_[mid] <= s_m) lo = mid; else hi = mid;
  }
  const Real len = arc_length_m_[hi] - arc_length_m_[lo];
  const Real t = (s_m - arc_length_m_[lo]) / len;
  return vertices_[lo] + t * (vertices_[hi] - vertices_[lo]);
}

}  // namespace vf
