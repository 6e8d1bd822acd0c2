#pragma once
// The closest point of eq. (9) on a polyline path, and its unit tangent,
// eqs. (10)-(11).
//
// ClosestPointTracker keeps s_hat continuous in time and exact (see
// docs/architecture.md, "Closest point"):
// - each tick it measures the segment of the last s_hat and, unless that is
//   certified nearer than the rest of its block (a bound kept like the
//   blocks' below), descends from it: it measures the segments toward which
//   the distance falls, and bounds the rest of that block (home) and the
//   blocks beyond by runs, along which the distance cannot fall (from the
//   blocks' turn radii: path.hpp). Where runs do not hold, it searches home.
//   A search measures only the segments that a bound from the block's chord
//   (the capsule's radius about the chord's line, and arc length along it)
//   leaves within reach of the best distance so far;
// - every other block carries a lower bound on its distance to the tool,
//   kept valid as the tool moves by the 1-Lipschitz property of distance
//   (bound - distance travelled since it was computed). The blocks within
//   kRingRadius of home (the ring) keep theirs here, so that the
//   neighbours' bounds, which travel along a dense path wears out every
//   tick or two, are renewed without climbing the tree; a min-tree over the
//   other blocks finds any whose bound undercuts the window's answer. The
//   ring spans home alone until an answer is certified (a search after a
//   rebuild takes blocks least bound first, from the tree), then grows by a
//   block on each side a tick;
// - such blocks are examined (a run's bound or the capsule's, then a
//   search), the ring's first, at most kMaxBlockChecksPerTick bounds and
//   kMaxBlockScansPerTick block searches per tick, and the tree's least key
//   is renewed early when it is about to undercut the answer, one a tick.
// No tick searches globally. On start-up, after reset(), after a jump of more
// than kRestartStep_m, when the path shrinks and when
// kMaxAppendedBlocksPerTick blocks or more are appended at once, the bounds are rebuilt from the
// blocks' capsules, at most
// kSweepWorkPerTick of work per tick; and when a tick's checks run out
// before every block is cleared, the next tick carries on from the keys
// refreshed so far. Until an answer is certified, update() returns an invalid
// point with `acquiring` set: the fixtures then take D = 0 (Mode::Degenerate,
// v = c c_tau f), so a hard fixture holds still and a soft one is isotropic
// at c_tau. For a tool that holds still it takes at most
// reacquire_tick_bound(capacity) ticks.
// So every valid answer equals the global minimiser of eq. (9) whenever that
// is unique. T is rebased to zero every kRebaseTravel_m of travel, spread
// over at most rebase_tick_bound(capacity) ticks of kRebaseNodesPerTick nodes.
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
  bool acquiring = false;       // not valid yet: the tracker is still certifying an answer
};

// Closest point over all segments. Ties go to the lowest segment index.
ClosestPoint closest_point_global(const Path& path, const Vec3& x);

struct TrackerStats {
  std::uint32_t acquisitions = 0;     // rebuilds of every bound (start-up, reset, a shorter path)
  std::uint32_t acquiring_ticks = 0;  // ticks that returned no certified answer
  std::uint32_t window_scans = 0;     // ticks that searched the home block
  std::uint32_t window_descents = 0;  // ticks that bounded the home block by a descent and runs instead
  std::uint32_t run_blocks = 0;       // blocks bounded by a run from home
  std::uint32_t early_renewals = 0;   // keys renewed before they undercut the answer
  std::uint32_t block_checks = 0;     // capsule bounds evaluated
  std::uint32_t block_scans = 0;      // blocks searched segment by segment
  std::uint32_t jumps = 0;            // the answer left the window for a closer block
  std::uint32_t segments_measured = 0;  // segments measured by searches, beyond the one of s_hat
  std::uint32_t rebases = 0;          // rebases of T (each spread over ticks)
};

class ClosestPointTracker {
 public:
  // A tracking tick's budget: enough for a tool 0.2 to 3 mm off a path
  // sampled every 24 um and moving up to 20 um a tick, where many blocks are
  // nearly as near as the answer and their keys run out together.
  static constexpr std::size_t kMaxBlockChecksPerTick = 12;
  static constexpr std::size_t kMaxBlockScansPerTick = 2;
  // From a rebuild of every bound to the first certified answer (the fixture
  // holds meanwhile), a tick checks at most this many capsules and scans at
  // most this many blocks, so that a re-acquiring tick costs no more than a
  // tracking one.
  static constexpr std::size_t kMaxBlockChecksPerAcquiringTick = 2;
  static constexpr std::size_t kMaxBlockScansPerAcquiringTick = 1;
  // A re-acquiring tick that measures more of home's segments than this
  // (besides the window's) scans no other block.
  static constexpr std::size_t kMaxHomeMeasurementsBesideAScan = 1;
  static_assert(kMaxBlockChecksPerAcquiringTick >= 1 && kMaxBlockChecksPerAcquiringTick <= kMaxBlockChecksPerTick,
                "a re-acquiring tick checks at least one capsule and no more than a tracking tick");
  static_assert(kMaxBlockScansPerAcquiringTick >= 1 && kMaxBlockScansPerAcquiringTick <= kMaxBlockScansPerTick,
                "a re-acquiring tick scans at least one block and no more than a tracking tick");
  // The ring: the blocks on each side of home whose bounds are kept here,
  // outside the min-tree.
  static constexpr std::size_t kRingRadius = 2;
  static constexpr std::size_t kRingBlocks = 2 * kRingRadius + 1;
  // A block this many blocks from home or fewer may be bounded by a run from
  // home (docs/architecture.md, "Closest point", Runs).
  static constexpr std::size_t kRunBlocks = 8;
  // A key that this many more steps like the tick's would bring under the
  // answer is renewed early, one a tick.
  static constexpr std::size_t kEarlyRenewalSteps = 2;
  // This many blocks or more appended at once rebuild every bound.
  static constexpr std::size_t kMaxAppendedBlocksPerTick = 8;
  // A step of the tool longer than this between two updates (a jump) rebuilds
  // every bound, as at start-up.
  static constexpr Real kRestartStep_m = 0.002F;
  // The rebuild's work per tick, in inner nodes (a minimum of two keys); a
  // leaf (a block's capsule bound) counts as kSweepLeafWork of them, as their
  // costs compare on the Cortex-M4 (about 11 and 70 instructions).
  static constexpr std::size_t kSweepWorkPerTick = 72;
  static constexpr std::size_t kSweepLeafWork = 6;
  // T is rebased to zero after this much travel, kRebaseNodesPerTick tree
  // nodes per tick.
  static constexpr Real kRebaseTravel_m = 0.25F;
  static constexpr std::size_t kRebaseNodesPerTick = 64;

  ClosestPointTracker(const ClosestPointTracker&) = delete;
  ClosestPointTracker& operator=(const ClosestPointTracker&) = delete;

  ClosestPoint update(const Path& path, const Vec3& x);
  void reset() { initialized_ = false; }
  const TrackerStats& stats() const { return stats_; }
  // A rebase of T is in progress (docs/architecture.md, "Closest point").
  bool rebasing() const { return rebase_next_ != 0; }

 protected:
  ClosestPointTracker(Real* tree, std::uint16_t* winner, std::size_t leaves)
      : tree_(tree), winner_(winner), leaves_(leaves) {}
  ~ClosestPointTracker() = default;

 private:
  // One tick's share of rebuilding every key; true when the tree is whole.
  // *work: the work done this tick.
  bool sweep(const Path& path, const Vec3& x, std::size_t* work);
  std::size_t min_block() const;
  ClosestPoint acquiring();
  void set_key(std::size_t block, Real key);
  // Two leaves' keys, their ancestors refreshed once where the paths meet.
  void set_keys(std::size_t block_a, Real key_a, std::size_t block_b, Real key_b);
  bool find_block_below(Real threshold, std::size_t* block) const;
  // The tree read and written through a rebase in progress (kRebasing), or not.
  template <bool kRebasing>
  Real node_key(std::size_t node) const;
  template <bool kRebasing>
  void set_node_key(std::size_t node, Real key);
  template <bool kRebasing>
  void set_key_in(std::size_t block, Real key);
  template <bool kRebasing>
  void set_keys_in(std::size_t block_a, Real key_a, std::size_t block_b, Real key_b);
  template <bool kRebasing>
  void refresh_node(std::size_t node);
  template <bool kRebasing>
  bool find_block_below_in(Real threshold, std::size_t* block) const;
  void rebase_step();
  // A leaf's key, read and written through a rebase in progress; the
  // ancestors of leaves [first, end) made whole again.
  Real leaf_key(std::size_t block) const;
  void set_leaf(std::size_t block, Real key);
  template <bool kRebasing>
  void refresh_leaves_in(std::size_t first, std::size_t end);
  void refresh_leaves(std::size_t first, std::size_t end);
  // The window moves to block `home`, and the ring with it.
  void move_ring(std::size_t home, std::size_t radius);
  void refresh_ring_least();

  Real* tree_;          // implicit binary tree: tree_[leaves_ + b] is block b's key
  // winner_[node]: the block of the least key below the node (ties to the
  // left), so that the least key's block is read at the root, not searched.
  std::uint16_t* winner_;
  std::size_t leaves_;  // a power of two >= block count
  std::size_t block_count_ = 0;
  std::uint32_t path_revision_ = 0;
  bool initialized_ = false;
  // rest_m_ - (T - rest_since_m_) bounds the distance to the segments of
  // last_.segment's block other than last_.segment, when rest_known_. The
  // travel since is taken apart from the bound, so that a tool that holds
  // still keeps it exactly: neighbouring segments of a dense path, seen from
  // afar, differ by less than T's rounding.
  Real rest_m_ = 0;
  Real rest_since_m_ = 0;
  // Re-acquiring: home_memory_m_[k] - T bounds segment k of block
  // home_memory_block_ (from its first); kNoBlock after a change of the path,
  // a rebuild or a rebase.
  static constexpr std::size_t kNoBlock = ~std::size_t{0};
  Real home_memory_m_[kSegmentsPerBlock] = {};
  std::size_t home_memory_block_ = kNoBlock;
  bool scan_owed_ = false;  // re-acquiring: the last tick searched home and left a block unscanned
  bool rest_known_ = false;
  std::size_t sweep_next_ = 0;  // next tree node of the rebuild; 2 * leaves_ - 1 when whole
  // A rebase in progress: nodes [1, rebase_next_) still hold key + rebase_offset_m_
  // (0: none).
  std::size_t rebase_next_ = 0;
  Real rebase_offset_m_ = 0;
  // The home block, and home_key_m_ - T, its distance at the last window.
  std::size_t home_block_ = 0;
  Real home_key_m_ = 0;
  // The ring, blocks [ring_first_, ring_end_) about home_block_ when
  // ring_valid_: their leaves hold kInfinity, and ring_key_m_[b - ring_first_]
  // - T bounds block b's distance (the home block's entry unused).
  Real ring_key_m_[kRingBlocks] = {};
  std::size_t ring_first_ = 0;
  std::size_t ring_end_ = 0;
  std::size_t ring_radius_ = 0;
  Real ring_least_m_ = 0;  // the least of the ring's keys but the home block's
  bool ring_valid_ = false;
  bool ring_settled_ = false;  // valid, grown to kRingRadius, and not cut short at the path's end
  Vec3 last_x_ = Vec3::Zero();
  Real travelled_m_ = 0;  // T: keys are lower bounds + T at the time they were set
  ClosestPoint last_;  // the last answer; not valid from a rebuild's start to a certified answer
  TrackerStats stats_;
};

constexpr std::size_t tracker_leaf_count(std::size_t vertex_capacity) {
  std::size_t n = 1;
  // bound: log2(path_block_count(vertex_capacity)) + 1 doublings, at compile time
  while (n < path_block_count(vertex_capacity)) n *= 2;
  return n;
}

// Ticks from start-up (or a jump whose answer the window cannot certify) to a
// certified answer, for a tool that holds still, on a path of
// `vertex_capacity` vertices: the rebuild (whose last tick certifies nothing
// when the rebuild filled over half of it), the tick that first searches home
// (and so scans no other block), then ticks that each clear at least
// kMaxBlockScansPerAcquiringTick blocks for good (a cleared block's key is at least
// the best distance, which only falls; the smaller capsule budget of a
// re-acquiring tick, at least 1, does not change that; home's bound, kept
// apart from the travel, holds exactly), then the certifying tick. Tested at
// full capacity with every block equally near (the tool at a circle's centre).
constexpr std::size_t reacquire_tick_bound(std::size_t vertex_capacity) {
  const std::size_t leaves = tracker_leaf_count(vertex_capacity);
  const std::size_t sweep_work = leaves * ClosestPointTracker::kSweepLeafWork + leaves - 1;
  const std::size_t blocks = path_block_count(vertex_capacity);
  // The leaf phase may leave up to kSweepLeafWork - 1 of a tick's work unused.
  const std::size_t sweep_ticks = (sweep_work + ClosestPointTracker::kSweepWorkPerTick - 1) /
                                      (ClosestPointTracker::kSweepWorkPerTick - ClosestPointTracker::kSweepLeafWork + 1) +
                                  1;
  return sweep_ticks + 1 +
         (blocks + ClosestPointTracker::kMaxBlockScansPerAcquiringTick - 1) /
             ClosestPointTracker::kMaxBlockScansPerAcquiringTick +
         1;
}

// Ticks a rebase of T takes: every tree node, kRebaseNodesPerTick per tick.
constexpr std::size_t rebase_tick_bound(std::size_t vertex_capacity) {
  return (2 * tracker_leaf_count(vertex_capacity) - 1 + ClosestPointTracker::kRebaseNodesPerTick - 1) /
         ClosestPointTracker::kRebaseNodesPerTick;
}

template <std::size_t Capacity = kDefaultPathCapacity>
class ClosestPointTrackerBuffer final : public ClosestPointTracker {
 public:
  ClosestPointTrackerBuffer() : ClosestPointTracker(tree_, winner_, tracker_leaf_count(Capacity)) {}

 private:
  static_assert(tracker_leaf_count(Capacity) <= 65536, "a block index fits the winners' 16 bits");
  Real tree_[2 * tracker_leaf_count(Capacity)] = {};
  std::uint16_t winner_[2 * tracker_leaf_count(Capacity)] = {};
};

}  // namespace vf
