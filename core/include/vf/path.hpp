#pragma once
// A reference path (eq. (8)) as a polyline in the base frame, with arc length,
// in storage of fixed capacity. Vertices are grouped in blocks of
// kSegmentsPerBlock segments, each with a bounding capsule (its chord, from
// the block's first vertex to its last, and a radius) and the least turn
// radius of its vertices, so that the closest-point tracker can bound the
// distance to whole blocks cheaply.
#include "vf/types.hpp"

#include <cstddef>

namespace vf {

constexpr std::size_t kDefaultPathCapacity = 1024;
// Long enough that beside a dense path few neighbours' bounds wear out each
// tick, short enough that a block's search fits a re-acquiring tick
// (docs/architecture.md, "Closest point").
constexpr std::size_t kSegmentsPerBlock = 16;

constexpr std::size_t path_block_count(std::size_t vertex_capacity) {
  return vertex_capacity < 2 ? 1 : (vertex_capacity - 2) / kSegmentsPerBlock + 1;
}

// The capsule about block b's chord, vertex(first_vertex) to vertex(last_vertex):
// it holds every segment of the block. turn_radius_m is a lower bound on
// rho_j = min(l_{j-1}, l_j) / |u_j - u_{j-1}| over the block's vertices, ends
// included (l: segment lengths, u: their unit directions; a path's end
// vertex does not turn): a tool nearer vertex j than rho_j cannot see the
// distance fall across it (docs/architecture.md, "Closest point", Runs).
struct PathBlock {
  Real radius_m = 0;
  Real turn_radius_m = kInfinity;
};

// The point of segment [a, b] nearest x: t in [0, 1] along it, and the
// squared distance. A zero-length [a, b] (only a block's chord can be one)
// gives a itself.
struct SegmentHit {
  Real distance2;
  Real t;
};

inline SegmentHit nearest_on_segment(const Vec3& a, const Vec3& b, const Vec3& x) {
  const Vec3 d = b - a;
  const Real len2 = d.squaredNorm();
  Real t = (x - a).dot(d) / len2;  // 0 / 0 for a zero-length chord: not > 0, so a
  Vec3 q;
  if (!(t > Real(0))) {
    t = 0;
    q = a;
  } else if (t >= Real(1)) {
    t = 1;
    q = b;  // the vertex itself, so both segments at a corner agree exactly
  } else {
    q = a + t * d;
  }
  return {(x - q).squaredNorm(), t};
}

enum class PathAppend : std::uint8_t { Ok, Full, NotFinite, Duplicate };

// The polyline. Storage is provided by PathBuffer<N>; everything that reads a
// path takes `const Path&`, independent of its capacity.
class Path {
 public:
  Path(const Path&) = delete;
  Path& operator=(const Path&) = delete;

  std::size_t size() const { return count_; }
  std::size_t capacity() const { return capacity_; }
  std::size_t segment_count() const { return count_ < 2 ? 0 : count_ - 1; }
  std::size_t block_count() const {
    return segment_count() == 0 ? 0 : (segment_count() - 1) / kSegmentsPerBlock + 1;
  }
  const Vec3& vertex(std::size_t i) const { return vertices_[i]; }
  // Arc length from the first vertex to vertex i, m.
  Real arc_length(std::size_t i) const { return arc_length_m_[i]; }
  Real length_m() const { return count_ == 0 ? Real(0) : arc_length_m_[count_ - 1]; }
  const PathBlock& block(std::size_t b) const { return blocks_[b]; }
  Real longest_segment_m() const { return longest_segment_m_; }
  // Block b holds segments [b K, (b + 1) K) (K = kSegmentsPerBlock), i.e.
  // vertices first_vertex(b) to last_vertex(b).
  static std::size_t first_vertex(std::size_t b) { return b * kSegmentsPerBlock; }
  std::size_t last_vertex(std::size_t b) const {
    const std::size_t last = first_vertex(b) + kSegmentsPerBlock;
    return last < count_ - 1 ? last : count_ - 1;
  }
  // Bumped by every change, so that a tracker notices edits.
  std::uint32_t revision() const { return revision_; }

  // Appends a vertex. Refuses non-finite points, a point that repeats the last
  // one (a zero-length segment has no tangent), and points beyond capacity.
  PathAppend append(const Vec3& p);
  void clear();

  // The point at arc length s (clamped to the path).
  Vec3 point_at(Real s_m) const;

 protected:
  Path(Vec3* vertices, Real* arc_length_m, PathBlock* blocks, std::size_t capacity)
      : vertices_(vertices), arc_length_m_(arc_length_m), blocks_(blocks), capacity_(capacity) {}
  ~Path() = default;

 private:
  void update_block(std::size_t b);
  // Vertex j (0 < j < size() - 1) has both its segments: its turn radius
  // joins its blocks'.
  void note_turn(std::size_t j);

  Vec3* vertices_;
  Real* arc_length_m_;
  PathBlock* blocks_;
  std::size_t capacity_;
  std::size_t count_ = 0;
  Real longest_segment_m_ = 0;
  std::uint32_t revision_ = 0;
};

template <std::size_t Capacity = kDefaultPathCapacity>
class PathBuffer final : public Path {
  static_assert(Capacity >= 2, "a path needs room for at least one segment");

 public:
  PathBuffer() : Path(vertices_, arc_length_m_, blocks_, Capacity) {}

 private:
  Vec3 vertices_[Capacity];
  Real arc_length_m_[Capacity] = {};
  PathBlock blocks_[path_block_count(Capacity)] = {};
};

}  // namespace vf
