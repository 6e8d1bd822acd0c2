#pragma once
// The closest point of eq. (9) on a polyline path, and its unit tangent,
// eqs. (10)-(11).
//
// ClosestPointTracker keeps s_hat continuous in time and exact (see
// docs/architecture.md, "Closest point"):
// - each tick it searches a window of two blocks (<= 2 * kSegmentsPerBlock
//   segments) around the last s_hat;
// - every other block carries a lower bound on its distance to the tool,
//   kept valid as the tool moves by the 1-Lipschitz property of distance
//   (bound - distance travelled since it was computed); a min-tree over the
//   blocks finds any block whose bound undercuts the window's answer;
// - such blocks are examined (sphere bound, then exact), at most
//   at most kMaxSphereChecksPerTick sphere bounds and kMaxBlockScansPerTick
//   exact block scans per tick; beyond that, and on start-up, it searches
//   globally.
// So the answer equals the global minimiser of eq. (9) whenever that is unique.
// Ties between neighbouring segments (the tool in the wedge outside a corner,
// where both clamp to the shared vertex) go to the lower index, exactly as in
// closest_point_global. A tie between distant parts of the path keeps the
// window's answer, which is what keeps s_hat continuous along a hairpin.
#include "vf/path.hpp"

namespace vf {

struct ClosestPoint {
  Vec3 point = Vec3::Zero();    // p(s_hat)
  Vec3 tangent = Vec3::Zero();  // delta_p, unit; zero when the path has no segment
  Real s_m = 0;                 // s_hat as arc length
  Real distance_m = 0;
  std::size_t segment = 0;
  bool valid = false;           // false for an empty path or a non-finite tool position
};

// Closest point over all segments. Ties go to the lowest segment index.
ClosestPoint closest_point_global(const Path& path, const Vec3& x);

struct TrackerStats {
  std::uint32_t global_searches = 0;
  std::uint32_t block_checks = 0;  // sphere bounds evaluated
  std::uint32_t block_scans = 0;   // blocks searched segment by segment
  std::uint32_t jumps = 0;   // the answer left the window for a closer block
};

class ClosestPointTracker {
 public:
  static constexpr std::size_t kMaxSphereChecksPerTick = 32;
  static constexpr std::size_t kMaxBlockScansPerTick = 4;

  ClosestPointTracker(const ClosestPointTracker&) = delete;
  ClosestPointTracker& operator=(const ClosestPointTracker&) = delete;

  ClosestPoint update(const Path& path, const Vec3& x);
  void reset() { initialized_ = false; }
  const TrackerStats& stats() const { return stats_; }

 protected:
  ClosestPointTracker(Real* tree, std::size_t leaves) : tree_(tree), leaves_(leaves) {}
  ~ClosestPointTracker() = default;

 private:
  ClosestPoint search_global(const Path& path, const Vec3& x);
  void set_key(std::size_t block, Real key);
  void rebuild_tree();
  bool find_below(std::size_t node, std::size_t node_lo, std::size_t node_hi, std::size_t lo,
                  std::size_t hi, Real threshold, std::size_t* block) const;
  bool find_block_below(std::size_t lo, std::size_t hi, Real threshold, std::size_t* block) const;

  Real* tree_;          // implicit binary tree: tree_[leaves_ + b] is block b's key
  std::size_t leaves_;  // a power of two >= block count
  std::size_t block_count_ = 0;
  std::uint32_t path_revision_ = 0;
  bool initialized_ = false;
  Vec3 last_x_ = Vec3::Zero();
  Real travelled_m_ = 0;  // T: keys are lower bounds + T at the time they were set
  ClosestPoint last_;
  TrackerStats stats_;
};

constexpr std::size_t tracker_leaf_count(std::size_t vertex_capacity) {
  std::size_t n = 1;
  while (n < path_block_count(vertex_capacity)) n *= 2;
  return n;
}

template <std::size_t Capacity = kDefaultPathCapacity>
class ClosestPointTrackerBuffer final : public ClosestPointTracker {
 public:
  ClosestPointTrackerBuffer() : ClosestPointTracker(tree_, tracker_leaf_count(Capacity)) {}

 private:
  Real tree_[2 * tracker_leaf_count(Capacity)] = {};
};

}  // namespace vf
