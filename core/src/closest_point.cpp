#include "vf/closest_point.hpp"

#include <cmath>

namespace vf {
namespace {

ClosestPoint make_result(const Path& path, std::size_t segment, Real t, Real distance2) {
  ClosestPoint r;
  const Vec3& a = path.vertex(segment);
  const Vec3& b = path.vertex(segment + 1);
  const Vec3 d = b - a;
  r.point = t >= Real(1) ? b : (t > Real(0) ? Vec3(a + t * d) : a);
  r.tangent = d / std::sqrt(d.squaredNorm());
  const Real length = path.arc_length(segment + 1) - path.arc_length(segment);
  r.s_m = path.arc_length(segment) + t * length;
  r.distance_m = std::sqrt(distance2);
  r.segment = segment;
  r.valid = true;
  return r;
}

ClosestPoint single_vertex(const Path& path, const Vec3& x) {
  ClosestPoint r;
  r.point = path.vertex(0);
  r.distance_m = std::sqrt((x - r.point).squaredNorm());
  r.valid = true;
  return r;
}

std::size_t first_segment(std::size_t block) { return block * kSegmentsPerBlock; }

// A lower bound on the distance from x to block b: to its capsule.
Real block_bound(const Path& path, std::size_t b, const Vec3& x) {
  const SegmentHit chord = nearest_on_segment(path.vertex(Path::first_vertex(b)), path.vertex(path.last_vertex(b)), x);
  return std::sqrt(chord.distance2) - path.block(b).radius_m;
}
std::size_t end_segment(const Path& path, std::size_t block) {
  const std::size_t end = first_segment(block) + kSegmentsPerBlock;
  return end < path.segment_count() ? end : path.segment_count();
}

}  // namespace

ClosestPoint closest_point_global(const Path& path, const Vec3& x) {
  if (path.size() == 0 || !is_finite(x)) return {};
  if (path.size() == 1) return single_vertex(path, x);
  std::size_t best = 0;
  SegmentHit best_hit = nearest_on_segment(path.vertex(0), path.vertex(1), x);
  // bound: Capacity - 1 segments of the PathBuffer; not called in a tick
  for (std::size_t i = 1; i < path.segment_count(); ++i) {
    const SegmentHit h = nearest_on_segment(path.vertex(i), path.vertex(i + 1), x);
    if (h.distance2 < best_hit.distance2) {
      best = i;
      best_hit = h;
    }
  }
  return make_result(path, best, best_hit.t, best_hit.distance2);
}

template <bool kRebasing>
Real ClosestPointTracker::node_key(std::size_t node) const {
  return kRebasing && node < rebase_next_ ? tree_[node] - rebase_offset_m_ : tree_[node];
}

template <bool kRebasing>
void ClosestPointTracker::set_node_key(std::size_t node, Real key) {
  tree_[node] = kRebasing && node < rebase_next_ ? key + rebase_offset_m_ : key;
}

template <bool kRebasing>
void ClosestPointTracker::refresh_node(std::size_t node) {
  const Real l = node_key<kRebasing>(2 * node);
  const Real r = node_key<kRebasing>(2 * node + 1);
  if (r < l) {
    set_node_key<kRebasing>(node, r);
    winner_[node] = winner_[2 * node + 1];
  } else {
    set_node_key<kRebasing>(node, l);
    winner_[node] = winner_[2 * node];
  }
}

template <bool kRebasing>
void ClosestPointTracker::set_key_in(std::size_t block, Real key) {
  std::size_t node = leaves_ + block;
  set_node_key<kRebasing>(node, key);
  // bound: log2(tracker_leaf_count(Capacity)) levels of the tree
  while (node > 1) {
    node /= 2;
    refresh_node<kRebasing>(node);
  }
}

template <bool kRebasing>
void ClosestPointTracker::set_keys_in(std::size_t block_a, Real key_a, std::size_t block_b, Real key_b) {
  // Every leaf is at the same depth (leaves_ is a power of two): the two
  // paths climb level by level, children before parents, and are one path
  // from where they meet.
  std::size_t a = leaves_ + block_a;
  std::size_t b = leaves_ + block_b;
  set_node_key<kRebasing>(a, key_a);
  set_node_key<kRebasing>(b, key_b);
  // bound: log2(tracker_leaf_count(Capacity)) levels of the tree
  while (a > 1) {
    a /= 2;
    b /= 2;
    refresh_node<kRebasing>(a);
    if (b != a) refresh_node<kRebasing>(b);
  }
}

void ClosestPointTracker::set_key(std::size_t block, Real key) {
  if (rebase_next_ == 0) {
    set_key_in<false>(block, key);
  } else {
    set_key_in<true>(block, key);
  }
}

void ClosestPointTracker::set_keys(std::size_t block_a, Real key_a, std::size_t block_b, Real key_b) {
  if (rebase_next_ == 0) {
    set_keys_in<false>(block_a, key_a, block_b, key_b);
  } else {
    set_keys_in<true>(block_a, key_a, block_b, key_b);
  }
}

template <bool kRebasing>
bool ClosestPointTracker::find_block_below_in(Real threshold, std::size_t* block) const {
  // Every inner node is the minimum of its children, and names the block
  // that holds it (ties to the left).
  if (!(node_key<kRebasing>(1) < threshold)) return false;
  *block = winner_[1];
  return true;
}

bool ClosestPointTracker::find_block_below(Real threshold, std::size_t* block) const {
  return rebase_next_ == 0 ? find_block_below_in<false>(threshold, block) : find_block_below_in<true>(threshold, block);
}

void ClosestPointTracker::rebase_step() {
  if (rebase_next_ == 0 && travelled_m_ > kRebaseTravel_m && sweep_next_ == 2 * leaves_ - 1) {
    // Rebase T to zero so that key - T keeps sub-micrometre resolution:
    // every node's key falls by the old T, a share of the nodes per tick.
    // Until a node's turn it reads as its stored key less the offset, so
    // the tree stays whole meanwhile (rounding is monotonic, so every inner
    // node stays the minimum of its children).
    rebase_offset_m_ = travelled_m_;
    rest_key_m_ -= travelled_m_;
    left_rest_key_m_ -= travelled_m_;
    home_key_m_ -= travelled_m_;
    travelled_m_ = 0;
    rebase_next_ = 2 * leaves_;
    ++stats_.rebases;
  }
  if (rebase_next_ == 0) return;
  // Highest index first: leaves, then inner nodes from the bottom up.
  const std::size_t stop = rebase_next_ > kRebaseNodesPerTick + 1 ? rebase_next_ - kRebaseNodesPerTick : 1;
  // bound: kRebaseNodesPerTick
  for (std::size_t node = rebase_next_ - 1; node >= stop; --node) tree_[node] -= rebase_offset_m_;
  rebase_next_ = stop == 1 ? 0 : stop;
}

bool ClosestPointTracker::sweep(const Path& path, const Vec3& x, std::size_t* work_done) {
  // Leaves first (a block's capsule bound, or no block), then the inner nodes
  // from the bottom up, so that each node's children are written before it.
  const std::size_t nodes = 2 * leaves_ - 1;
  std::size_t work = 0;
  // bound: kSweepWorkPerTick / kSweepLeafWork leaves
  for (; sweep_next_ < leaves_ && work + kSweepLeafWork <= kSweepWorkPerTick; ++sweep_next_) {
    const std::size_t b = sweep_next_;
    tree_[leaves_ + b] = b < block_count_ ? travelled_m_ + block_bound(path, b, x) : kInfinity;
    winner_[leaves_ + b] = static_cast<std::uint16_t>(b);
    work += b < block_count_ ? kSweepLeafWork : 1;
  }
  // bound: kSweepWorkPerTick inner nodes
  for (; sweep_next_ >= leaves_ && sweep_next_ < nodes && work < kSweepWorkPerTick; ++sweep_next_, ++work) {
    const std::size_t node = nodes - sweep_next_;  // leaves_ - 1 down to 1
    const Real l = tree_[2 * node];
    const Real r = tree_[2 * node + 1];
    tree_[node] = r < l ? r : l;
    winner_[node] = r < l ? winner_[2 * node + 1] : winner_[2 * node];
  }
  *work_done = work;
  return sweep_next_ == nodes;
}

std::size_t ClosestPointTracker::min_block() const {
  std::size_t block = 0;
  (void)find_block_below(kInfinity, &block);
  return block;
}

ClosestPoint ClosestPointTracker::acquiring() {
  ++stats_.acquiring_ticks;
  rest_known_ = false;
  left_known_ = false;
  ClosestPoint r;
  r.acquiring = true;
  return r;
}

void ClosestPointTracker::enter_home(const Path& path, const Vec3& x, std::size_t home) {
  // The block left behind gets back a key: its distance at the last window
  // (every one of its segments was measured or bounded there). When the
  // answer has just moved out of it, its nearest segment then is measured
  // again and the rest keep their bound: the segment beside the new answer
  // is then known as it is now, and the block does not undercut the new
  // answer as its old distance, less the travel since, would.
  // The window covers the new home; no search finds it.
  if (home_excluded_) {
    Real key = home_key_m_;
    if (left_known_ && left_segment_ / kSegmentsPerBlock == home_block_) {
      const SegmentHit h = nearest_on_segment(path.vertex(left_segment_), path.vertex(left_segment_ + 1), x);
      const Real measured = travelled_m_ + std::sqrt(h.distance2);
      const Real bound = measured < left_rest_key_m_ ? measured : left_rest_key_m_;
      if (bound > key) key = bound;
    }
    set_keys(home_block_, key, home, kInfinity);
  } else {
    set_key(home, kInfinity);
  }
  left_known_ = false;
  home_block_ = home;
  home_excluded_ = true;
}

ClosestPoint ClosestPointTracker::update(const Path& path, const Vec3& x) {
  if (path.size() == 0 || !is_finite(x)) {
    initialized_ = false;
    return {};
  }
  if (path.size() == 1) {
    initialized_ = false;
    return single_vertex(path, x);
  }
  if (block_count_ > leaves_) initialized_ = false;  // cannot happen with matching buffers
  const bool path_changed = path.revision() != path_revision_;
  if (path_changed) {
    rest_known_ = false;  // the home block may have gained segments
    left_known_ = false;
    const std::size_t old_blocks = block_count_;
    block_count_ = path.block_count();
    path_revision_ = path.revision();
    if (block_count_ > leaves_ || block_count_ < old_blocks ||
        block_count_ - old_blocks >= kMaxAppendedBlocksPerTick) {
      initialized_ = false;  // shorter, or more new blocks than a tick's checks: rebuild
    } else if (initialized_ && old_blocks > 0) {
      // Appended vertices: the last old block and all new ones have no bound
      // yet (the home block has none in the tree: the window measures it).
      // bound: kMaxAppendedBlocksPerTick blocks (more rebuild, above)
      for (std::size_t b = old_blocks - 1; b < block_count_; ++b) {
        if (!(home_excluded_ && b == home_block_)) set_key(b, -kInfinity);
      }
    }
  }
  if (block_count_ > leaves_) {
    block_count_ = leaves_;  // never index past the tree; search what fits
  }
  if (!initialized_) {
    block_count_ = path.block_count() < leaves_ ? path.block_count() : leaves_;
    ++stats_.acquisitions;
    sweep_next_ = 0;
    home_excluded_ = false;
    rebase_next_ = 0;  // the rebuild rewrites every node
    travelled_m_ = 0;
    last_x_ = x;
    initialized_ = true;
  }

  const Real step_m = std::sqrt((x - last_x_).squaredNorm());
  if (step_m > kRestartStep_m && sweep_next_ == 2 * leaves_ - 1) {
    // A jump: every key has fallen by the step, and fresh bounds find the
    // new answer sooner than the stale ones would.
    ++stats_.acquisitions;
    sweep_next_ = 0;
    home_excluded_ = false;
    rebase_next_ = 0;
  }
  travelled_m_ += step_m;
  last_x_ = x;
  rebase_step();
  if (sweep_next_ < 2 * leaves_ - 1) {
    const bool started_this_tick = sweep_next_ == 0;
    std::size_t sweep_work = 0;
    last_.valid = false;  // until an answer is certified: the smaller check budget
    if (!sweep(path, x, &sweep_work)) return acquiring();
    // Whole: the window starts at the block that may be nearest. It runs this
    // tick when the rebuild left it at least half a tick's work, or took this
    // one tick (a short path); otherwise next tick, so that no tick does a
    // full share of both.
    last_.segment = first_segment(min_block());
    rest_known_ = false;
    if (!started_this_tick && 2 * sweep_work > kSweepWorkPerTick) return acquiring();
  }

  // The window: the block holding s_hat, which has no key in the tree. While
  // s_hat stays inside its segment, and that segment is nearer than a bound
  // on the rest of the block, only that segment is measured; otherwise the
  // whole block is.
  const std::size_t home = last_.segment / kSegmentsPerBlock;
  if (!home_excluded_ || home != home_block_) enter_home(path, x, home);
  std::size_t best = last_.segment;
  SegmentHit best_hit = nearest_on_segment(path.vertex(best), path.vertex(best + 1), x);
  const bool within_segment = rest_known_ && best_hit.t > Real(0) &&
                              std::sqrt(best_hit.distance2) < rest_key_m_ - travelled_m_;
  if (!within_segment) {
    ++stats_.window_scans;
    best = first_segment(home);
    best_hit = SegmentHit{kInfinity, 0};
    Real rest2 = kInfinity;  // the nearest segment of the block but the best
    // bound: kSegmentsPerBlock
    for (std::size_t i = first_segment(home); i < end_segment(path, home); ++i) {
      const SegmentHit h = nearest_on_segment(path.vertex(i), path.vertex(i + 1), x);
      if (h.distance2 < best_hit.distance2) {
        rest2 = best_hit.distance2;
        best = i;
        best_hit = h;
      } else if (h.distance2 < rest2) {
        rest2 = h.distance2;
      }
    }
    stats_.segments_measured += static_cast<std::uint32_t>(end_segment(path, home) - first_segment(home) - 1);
    rest_key_m_ = travelled_m_ + std::sqrt(rest2);
    rest_known_ = true;
  }
  Real best_distance = std::sqrt(best_hit.distance2);
  home_key_m_ = travelled_m_ + best_distance;  // the block's distance, for when the window leaves it

  // Certify: every other block must be at least as far as the window's best.
  std::size_t checks = 0;
  std::size_t scans = 0;
  std::size_t candidate = 0;
  std::size_t cleared = leaves_;  // the last block this tick checked or scanned (none yet)
  const std::size_t max_checks = last_.valid ? kMaxBlockChecksPerTick : kMaxBlockChecksPerAcquiringTick;
  const std::size_t max_scans = last_.valid ? kMaxBlockScansPerTick : kMaxBlockScansPerAcquiringTick;
  // bound: kMaxBlockChecksPerTick + 1 searches (the next one returns)
  while (find_block_below(travelled_m_ + best_distance, &candidate)) {
    // The block just checked is found again only when its key, written
    // while a rebase is under way, reads a rounding below the value written
    // (stored as key + offset, read as stored - offset). It is no nearer
    // than the answer, and every other key reads at least as much as it:
    // none is nearer by more than the rebase's rounding. Without this, a
    // block that ties the answer (it shares the answer's vertex) would be
    // measured again and again, and a tool that stands still told
    // `acquiring`.
    if (candidate == cleared) break;
    if (checks == max_checks) {
      last_.segment = best;  // the next tick's window, and its keys so far, carry on
      return acquiring();
    }
    ++checks;
    ++stats_.block_checks;
    const Real bound = block_bound(path, candidate, x);
    if (bound >= best_distance) {
      set_key(candidate, travelled_m_ + bound);
      cleared = candidate;
      continue;
    }
    if (scans == max_scans) {
      last_.segment = best;
      return acquiring();
    }
    ++scans;
    ++stats_.block_scans;
    Real block_best2 = kInfinity;
    Real block_rest2 = kInfinity;  // the block's nearest segment but its best
    const std::size_t best_before = best;
    // bound: kSegmentsPerBlock
    for (std::size_t i = first_segment(candidate); i < end_segment(path, candidate); ++i) {
      const SegmentHit h = nearest_on_segment(path.vertex(i), path.vertex(i + 1), x);
      if (h.distance2 < block_best2) {
        block_rest2 = block_best2;
        block_best2 = h.distance2;
      } else if (h.distance2 < block_rest2) {
        block_rest2 = h.distance2;
      }
      if (h.distance2 < best_hit.distance2) {
        best = i;
        best_hit = h;
      }
    }
    const Real block_distance = std::sqrt(block_best2);
    set_key(candidate, travelled_m_ + block_distance);
    cleared = candidate;
    if (block_distance < best_distance) {
      best_distance = block_distance;
      ++stats_.jumps;
      // The answer moves to this block: the block it leaves is remembered
      // (its key is refreshed when the window follows), and this block's
      // other segments are bounded by the scan, as a window scan would.
      if (best_before / kSegmentsPerBlock == home) {
        left_segment_ = best_before;
        left_rest_key_m_ = rest_key_m_;
        left_known_ = rest_known_;
      }
      rest_key_m_ = travelled_m_ + std::sqrt(block_rest2);
      rest_known_ = true;
    }
  }
  if (best > 0 && !(best_hit.t > Real(0))) {
    // The answer is the segment's first vertex, which the previous segment
    // shares: in the wedge outside a corner both tie exactly. Ties go to the
    // lower index, as in the global search, so the answer never depends on
    // where the window or a block happens to start.
    const SegmentHit previous = nearest_on_segment(path.vertex(best - 1), path.vertex(best), x);
    if (previous.distance2 <= best_hit.distance2) {
      best -= 1;
      best_hit = previous;
      rest_known_ = false;  // best may now lie in the previous block
      left_known_ = false;
    }
  }
  last_ = make_result(path, best, best_hit.t, best_hit.distance2);
  return last_;
}

}  // namespace vf
