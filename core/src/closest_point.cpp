#include "vf/closest_point.hpp"

#include <cmath>

namespace vf {
namespace {

// Written in place: the tracker's answer is its own state, not a copy.
void make_result(const Path& path, std::size_t segment, Real t, Real distance2, ClosestPoint& r) {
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
  r.acquiring = false;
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
// The nearest segment found so far.
struct Nearest {
  std::size_t segment;
  SegmentHit hit;
};

// Lower bounds on the squared distance from x to the segments of one block:
// to its nearest segment (min2), and to every other one (rest2).
struct BlockBounds {
  Real min2;
  Real rest2;
  void add(Real d2) {
    if (d2 < min2) {
      rest2 = min2;
      min2 = d2;
    } else if (d2 < rest2) {
      rest2 = d2;
    }
  }
};

// Searches block b for a segment nearer x than `best`, measuring only the
// segments that a bound from the block's chord (a to c, of length |w|) does
// not rule out. Every point of the block's segments lies within radius_m of
// the chord's line (its vertices do, and distance to a line is convex) and,
// along the line from a, between lo_j = |w| - (s_c - s_j) and
// hi_j = s_{j+1} - s_a for segment j (no part of a path is shorter than its
// projection). So with U the tool's foot along the line and h its distance
// from it, segment j is at least sqrt(e_j^2 + (h - radius)^2) away, e_j being
// how far U lies outside [lo_j, hi_j]. Both ends grow with j: the segments
// that may be nearer than `best`, e_j < E = sqrt(best^2 - (h - radius)^2),
// are one run, found from the arc lengths alone. `measured`, when it is a
// segment of the block, was measured already and is `best`. Returns the
// bounds on the block's segments; *measurements counts those measured.
BlockBounds search_block(const Path& path, std::size_t b, const Vec3& x, std::size_t measured, Nearest& best,
                         std::uint32_t* measurements) {
  const Real measured2 = best.hit.distance2;
  const std::size_t first = Path::first_vertex(b);
  const std::size_t last = path.last_vertex(b);
  const Vec3& a = path.vertex(first);
  const Vec3 w = path.vertex(last) - a;
  const Vec3 ax = x - a;
  const Real length2 = w.squaredNorm();
  const Real t = ax.dot(w) / length2;
  const Real length = std::sqrt(length2);
  const Real foot_m = t * length;  // U
  const Real h = std::sqrt((ax - t * w).squaredNorm());
  // The rounding of arc length (a few ulps of s over a block's additions)
  // and of the foot: a relative pad keeps the bound below the distance.
  const Real pad_m = (path.arc_length(last) + length + std::fabs(foot_m) + h) * Real(9.5367432e-7);  // 2^-20
  const Real lateral = h - path.block(b).radius_m - pad_m;
  const Real lateral2 = lateral > Real(0) ? lateral * lateral : Real(0);
  const Real reach2 = best.hit.distance2 - lateral2;
  const Real reach_m = (reach2 > Real(0) ? std::sqrt(reach2) : Real(0)) + pad_m;  // E
  // A segment ending (along the line, hi_j) at or before from_m, or starting
  // (lo_j) at or after to_m, is at least E off along it. A chord of zero
  // length (a block that closes on itself) bounds nothing.
  const bool bounded = length2 > Real(0);
  const Real from_m = bounded ? path.arc_length(first) + foot_m - reach_m : -kInfinity;
  const Real to_m = bounded ? path.arc_length(last) - length + foot_m + reach_m : kInfinity;
  BlockBounds bounds{kInfinity, kInfinity};
  if (measured >= first && measured < last) bounds.add(measured2);
  std::size_t j = first;
  // bound: kSegmentsPerBlock
  while (j < last && !(path.arc_length(j + 1) > from_m)) ++j;
  if (j > first) {  // the nearest of the segments before the run
    const Real e = foot_m - (path.arc_length(j) - path.arc_length(first)) - pad_m;  // U - hi_{j-1}
    bounds.add(e > Real(0) ? e * e + lateral2 : lateral2);
  }
  // Local copies: stores through the references would reload them every
  // segment.
  Nearest nearest = best;
  std::uint32_t measured_here = 0;
  // bound: kSegmentsPerBlock
  for (; j < last && path.arc_length(j) < to_m; ++j) {
    if (j == measured) continue;
    const SegmentHit hit = nearest_on_segment(path.vertex(j), path.vertex(j + 1), x);
    ++measured_here;
    bounds.add(hit.distance2);
    // Ties within a block go to the lower index, as in the global search;
    // a block elsewhere must be strictly nearer to take the answer.
    if (hit.distance2 < nearest.hit.distance2 ||
        (hit.distance2 == nearest.hit.distance2 && j < nearest.segment && nearest.segment < last)) {
      nearest = Nearest{j, hit};
    }
  }
  best = nearest;
  *measurements += measured_here;
  if (j < last) {  // the nearest of the segments after the run
    const Real e = (path.arc_length(j) - (path.arc_length(last) - length)) - foot_m - pad_m;  // lo_j - U
    bounds.add(e > Real(0) ? e * e + lateral2 : lateral2);
  }
  return bounds;
}

// Re-acquiring, home is searched from what its last search left:
// memory_m[k] - T bounds the distance to its segment k (k from the block's
// first), so that only the segments whose bounds undercut the best so far
// are measured again, and then remembered. When the tool moves fast beside
// a coarse path, and home's rest bound wears out on every tick, few are.
// Without a memory (`remembered` false) every segment is measured. `best`
// is the window's segment, measured already. Returns the bounds on the
// block's segments; *measurements counts those measured.
BlockBounds search_home_remembering(const Path& path, std::size_t home, const Vec3& x, Real travelled_m,
                                    bool remembered, Real* memory_m, Nearest& best, std::uint32_t* measurements) {
  const std::size_t first = Path::first_vertex(home);
  const std::size_t last = path.last_vertex(home);
  const std::size_t window = best.segment;
  const Real window2 = best.hit.distance2;
  Real best_m = std::sqrt(window2);
  BlockBounds bounds{kInfinity, kInfinity};
  // The least remembered bound: every one is beyond the best, so that only
  // the least can be the block's second.
  Real remembered_m = kInfinity;
  std::uint32_t measured_here = 0;
  // bound: kSegmentsPerBlock
  for (std::size_t j = first; j < last; ++j) {
    Real& memory = memory_m[j - first];
    if (j == window) {
      memory = travelled_m + std::sqrt(window2);
      bounds.add(window2);
      continue;
    }
    const Real bound_m = memory - travelled_m;
    if (remembered && bound_m > best_m) {
      if (bound_m < remembered_m) remembered_m = bound_m;
      continue;
    }
    const SegmentHit hit = nearest_on_segment(path.vertex(j), path.vertex(j + 1), x);
    ++measured_here;
    const Real hit_m = std::sqrt(hit.distance2);
    memory = travelled_m + hit_m;
    bounds.add(hit.distance2);
    // Ties within the block go to the lower index (best is in it).
    if (hit.distance2 < best.hit.distance2 || (hit.distance2 == best.hit.distance2 && j < best.segment)) {
      best = Nearest{j, hit};
      best_m = hit_m;
    }
  }
  if (remembered_m < kInfinity) bounds.add(remembered_m * remembered_m);
  *measurements += measured_here;
  return bounds;
}

// Runs: the distance to x cannot fall along the path away from a vertex m
// where it does not fall, across every vertex j with |v_j - x| <= rho_j (the
// blocks' turn radii, path.hpp). Forward, with F(s) = |p(s) - x|^2 and
// g_j = (v_j - x).u_j (half F's slope leaving v_j): along segment j the
// slope's half grows from g_j to g_j + l_j, and at v_{j+1} it is
// g_{j+1} = g_j + l_j + (v_{j+1} - x).(u_{j+1} - u_j) >= g_j + l_j - |v_{j+1} - x| |u_{j+1} - u_j|
// >= g_j. So g_m >= 0 keeps F non-decreasing; backward is the mirror image.
// As |v_j - x| <= |v_m - x| + |s_j - s_m|, a block whose turn radius is at
// least |v_m - x| + (its farthest arc length from s_m) lies in the run: no
// point of it is nearer than v_m, and its nearest is its vertex nearest m.

// How far two computed distances from x to segments near the answer may
// differ from the true ones between them: each rounds the foot's
// coordinates (a few ulps of the largest, below |x| + the distance + a
// segment) and its place along the segment (a few ulps of the segment's
// length). A run proves that the true distance does not fall; what lies
// beyond one is left unmeasured only when it is more than this farther than
// the answer, so that the answer stays the one a global search computes.
Real distance_rounding_m(const Path& path, const Vec3& x, Real distance_m) {
  return (x.cwiseAbs().maxCoeff() + distance_m + 2 * path.longest_segment_m()) * Real(9.5367432e-7);  // 2^-20
}

// A run from a vertex m that the descent reached, forward or backward,
// certified a block beyond home at a time as the tick asks.
struct Run {
  bool open = false;
  std::size_t reach = 0;  // blocks beyond home certified
  // Blocks beyond home holding segments the descent measured: a block in the
  // run beyond them is as near as its vertex nearest home.
  std::size_t measured_blocks = 0;
  Real limit_m = 0;       // forward: |v_m - x| - s_m + pad; backward: |v_m - x| + s_m + pad
  Real floor_m = 0;       // |v_m - x| less the rounding: no point of the run is nearer
  Real margin_m = 0;      // distance_rounding_m
};

// Starts a run from vertex m, at distance_m from x, where the distance does
// not fall; the caller opens it once m's block holds the rest of the run.
// The pad covers the rounding of arc length and of the distance, a few ulps
// of each.
void start_run(const Path& path, std::size_t m, Real distance_m, bool forward, Real margin_m, Run& run) {
  const Real pad_m = (path.length_m() + distance_m) * Real(9.5367432e-7);  // 2^-20
  run.limit_m = (forward ? distance_m - path.arc_length(m) : distance_m + path.arc_length(m)) + pad_m;
  run.floor_m = distance_m - margin_m;
  run.margin_m = margin_m;
}

// Certifies the run's blocks beyond home, in order, up to `steps` of them
// (run.reach counts those certified). Runs start in the descent: a tick
// whose window needed none (the window's segment was certified nearer than
// the rest of its block) bounds the blocks beside home by their capsules.
void extend_run(const Path& path, std::size_t home, bool forward, std::size_t steps, Run& run) {
  if (!run.open || run.reach >= steps) return;
  // Local copies: the stores to `run` would otherwise reload the path's
  // fields on every block.
  const Real limit_m = run.limit_m;
  std::size_t reach = run.reach;
  bool open = true;
  if (forward) {
    const std::size_t last_block = path.block_count() - 1;
    // bound: kRunBlocks blocks a tick (steps <= kRunBlocks)
    while (reach < steps) {
      const std::size_t b = home + reach + 1;
      const Real end_m = b < last_block ? path.arc_length(Path::first_vertex(b + 1)) : path.length_m();
      if (!(path.block(b).turn_radius_m - end_m >= limit_m)) {
        open = false;
        break;
      }
      ++reach;
    }
  } else {
    // bound: kRunBlocks blocks a tick (steps <= kRunBlocks)
    while (reach < steps) {
      const std::size_t b = home - reach - 1;
      if (!(path.block(b).turn_radius_m + path.arc_length(Path::first_vertex(b)) >= limit_m)) {
        open = false;
        break;
      }
      ++reach;
    }
  }
  run.reach = reach;
  run.open = open;
}

// The home block without a search. From the window's segment, each segment
// toward which the distance falls, or which the rounding could make nearer,
// is measured (at most kDescentSteps a side, into the next blocks if need
// be), and the rest of the block of each last vertex reached must lie in a
// run from it, which then goes on (ahead, behind). False when that fails for
// home: it is then searched. The answer may end in a neighbour block.
// *rest2 bounds the squared distance to the answer's block's other segments.
constexpr std::size_t kDescentSteps = 2;
bool descend_home(const Path& path, std::size_t home, const Vec3& x, Real margin_m, Nearest& best, Real* rest2,
                  Run& ahead_run, Run& behind_run, std::uint32_t* measurements) {
  const std::size_t first = Path::first_vertex(home);
  const std::size_t last = path.last_vertex(home);
  Real best_m = std::sqrt(best.hit.distance2);
  // Too tight a turn for any run through the block (as on a coarse path).
  if (!(path.block(home).turn_radius_m >= best_m + path.arc_length(last) - path.arc_length(first))) return false;
  Real rest_m = kInfinity;
  const auto take = [&](std::size_t segment, const SegmentHit& hit, bool ties_win) {
    ++*measurements;
    const Real hit_m = std::sqrt(hit.distance2);
    if (hit.distance2 < best.hit.distance2 || (ties_win && hit.distance2 == best.hit.distance2)) {
      rest_m = best_m < rest_m ? best_m : rest_m;
      best = Nearest{segment, hit};
      best_m = hit_m;
    } else if (hit_m < rest_m) {
      rest_m = hit_m;
    }
  };
  const std::size_t segments = path.segment_count();
  std::size_t ahead = best.segment + 1;
  std::size_t behind = best.segment;
  // bound: kDescentSteps + 1
  for (std::size_t steps = 0; ahead < segments; ++steps) {
    const Vec3 r = path.vertex(ahead) - x;
    const Real d_m = std::sqrt(r.squaredNorm());
    if (r.dot(path.vertex(ahead + 1) - path.vertex(ahead)) >= Real(0) && d_m - margin_m > best_m) {
      const std::size_t b = ahead / kSegmentsPerBlock;  // the block of segment `ahead`
      start_run(path, ahead, d_m, true, margin_m, ahead_run);
      ahead_run.open = path.block(b).turn_radius_m - path.arc_length(path.last_vertex(b)) >= ahead_run.limit_m;
      if (!ahead_run.open) {
        if (b == home) return false;
      } else {
        ahead_run.reach = b - home;
        ahead_run.measured_blocks = (ahead - 1) / kSegmentsPerBlock - home;
        rest_m = ahead_run.floor_m < rest_m ? ahead_run.floor_m : rest_m;
      }
      break;
    }
    if (steps == kDescentSteps) {
      if (ahead < last) return false;
      break;  // home's side measured; the next block is examined as any
    }
    take(ahead, nearest_on_segment(path.vertex(ahead), path.vertex(ahead + 1), x), false);
    ++ahead;
  }
  // bound: kDescentSteps + 1
  for (std::size_t steps = 0; behind > 0; ++steps) {
    const Vec3 r = path.vertex(behind) - x;
    const Real d_m = std::sqrt(r.squaredNorm());
    if (r.dot(path.vertex(behind) - path.vertex(behind - 1)) <= Real(0) && d_m - margin_m > best_m) {
      const std::size_t b = (behind - 1) / kSegmentsPerBlock;  // the block of segment `behind - 1`
      start_run(path, behind, d_m, false, margin_m, behind_run);
      behind_run.open = path.block(b).turn_radius_m + path.arc_length(Path::first_vertex(b)) >= behind_run.limit_m;
      if (!behind_run.open) {
        if (b == home) return false;
      } else {
        behind_run.reach = home - b;
        behind_run.measured_blocks = home - behind / kSegmentsPerBlock;
        rest_m = behind_run.floor_m < rest_m ? behind_run.floor_m : rest_m;
      }
      break;
    }
    if (steps == kDescentSteps) {
      if (behind > first) return false;
      break;
    }
    // Ties go to the lower index.
    take(behind - 1, nearest_on_segment(path.vertex(behind - 1), path.vertex(behind), x), true);
    --behind;
  }
  // An answer in a neighbour block: its other segments are bounded only
  // when a run holds the rest of it.
  const std::size_t answer_block = best.segment / kSegmentsPerBlock;
  const Run& answer_run = answer_block > home ? ahead_run : behind_run;
  if (answer_block != home && !(answer_run.open && answer_run.reach >= 1)) rest_m = 0;
  *rest2 = rest_m * rest_m;
  return true;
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
  ClosestPoint r;
  make_result(path, best, best_hit.t, best_hit.distance2, r);
  return r;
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
    rest_since_m_ -= travelled_m_;
    home_key_m_ -= travelled_m_;
    ring_least_m_ -= travelled_m_;
    // bound: kRingBlocks
    for (Real& key : ring_key_m_) key -= travelled_m_;
    travelled_m_ = 0;
    rebase_next_ = 2 * leaves_;
    home_memory_block_ = kNoBlock;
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

// The rest bound is kept: it bounds the other segments of last_.segment's
// block, which every return here leaves as the block of the best answer so
// far (or, during a rebuild, untouched until the rebuild ends and resets it),
// so that the next tick need not search that block again.
ClosestPoint ClosestPointTracker::acquiring() {
  ++stats_.acquiring_ticks;
  ClosestPoint r;
  r.acquiring = true;
  return r;
}

Real ClosestPointTracker::leaf_key(std::size_t block) const {
  return rebase_next_ == 0 ? node_key<false>(leaves_ + block) : node_key<true>(leaves_ + block);
}

void ClosestPointTracker::set_leaf(std::size_t block, Real key) {
  if (rebase_next_ == 0) {
    set_node_key<false>(leaves_ + block, key);
  } else {
    set_node_key<true>(leaves_ + block, key);
  }
}

template <bool kRebasing>
void ClosestPointTracker::refresh_leaves_in(std::size_t first, std::size_t end) {
  std::size_t lo = leaves_ + first;
  std::size_t hi = leaves_ + end - 1;
  // bound: log2(tracker_leaf_count(Capacity)) levels of the tree
  while (lo > 1) {
    lo /= 2;
    hi /= 2;
    // bound: kRingBlocks + 1 nodes a level (the leaves of one ring)
    for (std::size_t node = lo; node <= hi; ++node) refresh_node<kRebasing>(node);
  }
}

void ClosestPointTracker::refresh_leaves(std::size_t first, std::size_t end) {
  if (rebase_next_ == 0) {
    refresh_leaves_in<false>(first, end);
  } else {
    refresh_leaves_in<true>(first, end);
  }
}

void ClosestPointTracker::move_ring(std::size_t home, std::size_t radius) {
  // The ring is the blocks within kRingRadius of home; their keys live here,
  // and their leaves hold kInfinity, so that keeping a neighbour's bound
  // (which the tool's travel along a dense path wears out every few ticks)
  // never climbs the tree. A block leaving the ring takes its key back to
  // its leaf; a block entering brings its leaf's key. The home block's key
  // is its distance at the last window.
  const std::size_t first = home > radius ? home - radius : 0;
  const std::size_t end = home + radius + 1 < block_count_ ? home + radius + 1 : block_count_;
  Real keys[kRingBlocks];
  // The leaves that change: the blocks leaving (their keys) and entering
  // (kInfinity).
  std::size_t changed[2 * kRingBlocks];
  Real changed_key[2 * kRingBlocks];
  std::size_t changes = 0;
  // bound: kRingBlocks
  for (std::size_t b = first; b < end; ++b) {
    const bool kept = ring_valid_ && b >= ring_first_ && b < ring_end_;
    keys[b - first] = !kept ? leaf_key(b) : (b == home_block_ ? home_key_m_ : ring_key_m_[b - ring_first_]);
    if (!kept) {
      changed[changes] = b;
      changed_key[changes++] = kInfinity;
    }
  }
  if (ring_valid_) {
    // bound: kRingBlocks
    for (std::size_t b = ring_first_; b < ring_end_; ++b) {
      if (b >= first && b < end) continue;
      changed[changes] = b;
      changed_key[changes++] = b == home_block_ ? home_key_m_ : ring_key_m_[b - ring_first_];
    }
  }
  // The first loop wrote keys[0, end - first), which cppcheck cannot see.
  // bound: kRingBlocks
  for (std::size_t b = first; b < end; ++b) ring_key_m_[b - first] = keys[b - first];  // cppcheck-suppress uninitvar
  // A move by one block changes two leaves: one climb of the tree for both.
  if (changes == 1) {
    set_key(changed[0], changed_key[0]);
  } else if (changes == 2) {
    set_keys(changed[0], changed_key[0], changed[1], changed_key[1]);
  } else if (changes > 2) {
    // bound: 2 kRingBlocks
    for (std::size_t i = 0; i < changes; ++i) set_leaf(changed[i], changed_key[i]);
    if (ring_valid_) refresh_leaves(ring_first_, ring_end_);
    refresh_leaves(first, end);
  }
  ring_first_ = first;
  ring_end_ = end;
  ring_radius_ = radius;
  ring_valid_ = true;
  // Whole: grown, and not cut short by a path end that may yet grow.
  ring_settled_ = radius == kRingRadius && end == home + radius + 1;
  home_block_ = home;
  refresh_ring_least();
}

void ClosestPointTracker::refresh_ring_least() {
  Real least = kInfinity;
  // bound: kRingBlocks
  for (std::size_t b = ring_first_; b < ring_end_; ++b) {
    const Real key = ring_key_m_[b - ring_first_];
    if (b != home_block_ && key < least) least = key;
  }
  ring_least_m_ = least;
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
    home_memory_block_ = kNoBlock;  // and its memory holds none of theirs
    ring_settled_ = false;  // the ring may reach blocks appended at its end
    const std::size_t old_blocks = block_count_;
    block_count_ = path.block_count();
    path_revision_ = path.revision();
    if (block_count_ > leaves_ || block_count_ < old_blocks ||
        block_count_ - old_blocks >= kMaxAppendedBlocksPerTick) {
      initialized_ = false;  // shorter, or more new blocks than a tick's checks: rebuild
    } else if (initialized_ && old_blocks > 0) {
      // Appended vertices: the last old block and all new ones have no bound
      // yet (the window measures the home block again: rest_known_).
      // bound: kMaxAppendedBlocksPerTick blocks (more rebuild, above)
      for (std::size_t b = old_blocks - 1; b < block_count_; ++b) {
        if (ring_valid_ && b >= ring_first_ && b < ring_end_) {
          ring_key_m_[b - ring_first_] = -kInfinity;
          ring_least_m_ = -kInfinity;
        } else {
          set_key(b, -kInfinity);
        }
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
    ring_valid_ = false;  // the rebuild writes every leaf
    ring_settled_ = false;
    rebase_next_ = 0;  // the rebuild rewrites every node
    travelled_m_ = 0;
    last_x_ = x;
    initialized_ = true;
    home_memory_block_ = kNoBlock;  // T starts again from zero
  }

  const Real step_m = std::sqrt((x - last_x_).squaredNorm());
  if (step_m > kRestartStep_m && sweep_next_ == 2 * leaves_ - 1) {
    // A jump: every key has fallen by the step, and fresh bounds find the
    // new answer sooner than the stale ones would.
    ++stats_.acquisitions;
    sweep_next_ = 0;
    ring_valid_ = false;  // the rebuild writes every leaf
    ring_settled_ = false;
    rebase_next_ = 0;
  }
  travelled_m_ += step_m;
  last_x_ = x;
  if (rebase_next_ != 0 || travelled_m_ > kRebaseTravel_m) rebase_step();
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
    scan_owed_ = false;
    if (!started_this_tick && 2 * sweep_work > kSweepWorkPerTick) return acquiring();
  }

  // The window: the block holding s_hat, which has no key in the tree. While
  // s_hat stays inside its segment, and that segment is nearer than a bound
  // on the rest of the block, only that segment is measured; otherwise the
  // block is searched.
  const std::size_t home = last_.segment / kSegmentsPerBlock;
  // The ring spans the home block alone until an answer is certified (a
  // search after a rebuild takes the blocks least key first, from the tree),
  // then grows by a block on each side a tick, so that no tick climbs the
  // tree for more than two leaves.
  // Once it is whole (ring_settled_), only a move of home moves it.
  if (!ring_settled_ || home != home_block_) {
    const std::size_t ring_radius =
        !ring_valid_ ? 0 : (last_.valid && ring_radius_ < kRingRadius ? ring_radius_ + 1 : ring_radius_);
    if (!ring_valid_ || home != home_block_ || ring_radius != ring_radius_ ||
        (ring_end_ < block_count_ && ring_end_ <= home + ring_radius_)) {
      move_ring(home, ring_radius);
    }
  }
  std::size_t best = last_.segment;
  SegmentHit best_hit = nearest_on_segment(path.vertex(best), path.vertex(best + 1), x);
  const bool within_segment = rest_known_ && best_hit.t > Real(0) &&
                              std::sqrt(best_hit.distance2) <= rest_m_ - (travelled_m_ - rest_since_m_);
  // Runs from the home block (docs/architecture.md, "Closest point", Runs).
  Run ahead;
  Run behind;
  // Runs only while tracking: a re-acquiring tick keeps to the capsules'
  // bounds, whose cost its smaller budget bounds.
  const bool tracking = last_.valid;
  // A re-acquiring tick measures the segments of one block at most, besides
  // the window's and kMaxHomeMeasurementsBesideAScan of home's: home's, from
  // what its last search left, or another block's. A tick that measured more
  // of home's than that, and then found a block to scan, leaves the scan to
  // the next tick, which does not search home (and so certifies nothing). A
  // tool that holds still keeps home's bounds, and scans a block on every
  // tick after the first.
  const bool home_skipped = !within_segment && !tracking && scan_owed_;
  scan_owed_ = false;
  bool home_measured_acquiring = false;
  if (!within_segment && !home_skipped) {
    Nearest nearest{best, best_hit};
    BlockBounds bounds{0, 0};
    if (tracking && descend_home(path, home, x, distance_rounding_m(path, x, std::sqrt(best_hit.distance2)), nearest, &bounds.rest2, ahead, behind, &stats_.segments_measured)) {
      ++stats_.window_descents;
      bounds.min2 = nearest.hit.distance2;
    } else {
      ++stats_.window_scans;
      if (tracking) {
        ahead = Run{};  // what the descent left
        behind = Run{};
        nearest = Nearest{best, best_hit};
        bounds = search_block(path, home, x, best, nearest, &stats_.segments_measured);
      } else {
        std::uint32_t home_measured = 0;
        bounds = search_home_remembering(path, home, x, travelled_m_, home_memory_block_ == home, home_memory_m_,
                                         nearest, &home_measured);
        stats_.segments_measured += home_measured;
        home_memory_block_ = home;
        home_measured_acquiring = home_measured > kMaxHomeMeasurementsBesideAScan;
      }
    }
    best = nearest.segment;
    best_hit = nearest.hit;
    rest_m_ = std::sqrt(bounds.rest2);
    rest_since_m_ = travelled_m_;
    rest_known_ = true;
    home_key_m_ = travelled_m_ + std::sqrt(bounds.min2);  // for when the window leaves the block
  }
  Real best_distance = std::sqrt(best_hit.distance2);
  if (within_segment) home_key_m_ = travelled_m_ + best_distance;

  // Certify: every other block must be at least as far as the window's best.
  std::size_t checks_left = last_.valid ? kMaxBlockChecksPerTick : kMaxBlockChecksPerAcquiringTick;
  std::size_t scans_left = tracking ? kMaxBlockScansPerTick : kMaxBlockScansPerAcquiringTick;
  // The bound a run from home gives block b, measuring no segment, or none
  // (-kInfinity) when no run reaches b: a block the descent entered is as
  // far as the answer (the rest of it lies in the run, and it may hold the
  // answer), any other as near as its vertex nearest home.
  const auto run_bound = [&](std::size_t b) -> Real {
    const bool forward = b > home;
    Run& run = forward ? ahead : behind;
    const std::size_t steps = forward ? b - home : home - b;
    if (steps <= kRunBlocks) extend_run(path, home, forward, steps, run);
    if (run.reach < steps) return -kInfinity;  // no run without a descent
    ++stats_.run_blocks;
    if (steps <= run.measured_blocks) return best_distance;
    return std::sqrt((path.vertex(forward ? Path::first_vertex(b) : path.last_vertex(b)) - x).squaredNorm()) -
           run.margin_m;
  };
  // A bound on block b's distance that measures no segment: a run's, else
  // its capsule's.
  const auto cheap_bound = [&](std::size_t b) {
    const Real bound = run_bound(b);
    return bound > -kInfinity ? bound : block_bound(path, b, x);
  };
  // A block whose bound undercuts the answer: its cheap bound, and when that
  // undercuts too, a search. *key becomes its new bound (+ T); false when the
  // tick's budget ran out first.
  const auto examine = [&](std::size_t b, Real* key) {
    if (checks_left == 0) return false;
    --checks_left;
    ++stats_.block_checks;
    const Real bound = cheap_bound(b);
    if (bound >= best_distance) {
      *key = travelled_m_ + bound;
      return true;
    }
    if (scans_left == 0 || home_measured_acquiring) {
      scan_owed_ = home_measured_acquiring;
      return false;
    }
    --scans_left;
    ++stats_.block_scans;
    Nearest nearest{best, best_hit};
    const BlockBounds bounds = search_block(path, b, x, path.segment_count(), nearest, &stats_.segments_measured);
    best = nearest.segment;
    best_hit = nearest.hit;
    const Real block_distance = std::sqrt(bounds.min2);
    *key = travelled_m_ + block_distance;
    if (block_distance < best_distance) {
      // The answer moves to this block, whose other segments the search bounded.
      best_distance = block_distance;
      ++stats_.jumps;
      rest_m_ = std::sqrt(bounds.rest2);
      rest_since_m_ = travelled_m_;
      rest_known_ = true;
    }
    return true;
  };
  // The ring first: its keys are checked here, not in the tree, and only
  // when the least of them undercuts the answer.
  if (ring_least_m_ < travelled_m_ + best_distance) {
    Real least = kInfinity;
    // bound: kRingBlocks
    for (std::size_t b = ring_first_; b < ring_end_; ++b) {
      if (b == home) continue;
      Real& key = ring_key_m_[b - ring_first_];
      if (key < travelled_m_ + best_distance) {
        const Real near_m = run_bound(b);
        if (near_m >= best_distance) {
          key = travelled_m_ + near_m;
        } else if (!examine(b, &key)) {
          last_.segment = best;  // the next tick's window, and its keys so far, carry on
          return acquiring();
        }
      }
      if (key < least) least = key;
    }
    ring_least_m_ = least;
  }
  std::size_t candidate = 0;
  std::size_t cleared = leaves_;  // the last block this tick examined (none yet)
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
    Real key = 0;
    if (!examine(candidate, &key)) {
      last_.segment = best;
      return acquiring();
    }
    set_key(candidate, key);
    cleared = candidate;
  }
  // One early renewal a tick: the tree's least key, when kEarlyRenewalSteps
  // more steps like this tick's would bring it under the answer, is renewed
  // now from a bound that measures nothing, so that keys running out
  // together are renewed over several ticks rather than on one.
  if (tracking && checks_left > 0 &&
      find_block_below(travelled_m_ + best_distance + Real(kEarlyRenewalSteps) * step_m, &candidate) &&
      candidate != cleared) {
    --checks_left;
    ++stats_.early_renewals;
    const Real key = travelled_m_ + cheap_bound(candidate);
    if (key > leaf_key(candidate)) set_key(candidate, key);
  }
  if (home_skipped) {  // home's other segments are not bounded this tick
    last_.segment = best;
    return acquiring();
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
    }
  }
  make_result(path, best, best_hit.t, best_hit.distance2, last_);
  return last_;
}

}  // namespace vf
