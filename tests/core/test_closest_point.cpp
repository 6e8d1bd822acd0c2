// The closest point of eq. (9) on polylines: exact against brute force,
// continuous along a hairpin, cheap per tick, and re-acquired within a stated
// number of ticks of bounded work.
#include "vf/closest_point.hpp"
#include "vf/fixture.hpp"

#include <Eigen/Geometry>

#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>

using vf::Real;
using vf::Vec3;

namespace {

// Brute force in double: the distance to every segment.
double brute_force_distance(const vf::Path& path, const Vec3& x, double* second_best) {
  double best = 1e300;
  std::size_t best_i = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector3d a = path.vertex(i).cast<double>();
    const Eigen::Vector3d b = path.vertex(i + 1).cast<double>();
    const Eigen::Vector3d xd = x.cast<double>();
    const Eigen::Vector3d d = b - a;
    double t = (xd - a).dot(d) / d.squaredNorm();
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    const double dist = (xd - (a + t * d)).norm();
    if (dist < best) {
      best = dist;
      best_i = i;
    }
  }
  // The best distance among segments not adjacent to the winner (a shared
  // vertex makes neighbours tie legitimately).
  double second = 1e300;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (i + 1 >= best_i && i <= best_i + 1) continue;
    const Eigen::Vector3d a = path.vertex(i).cast<double>();
    const Eigen::Vector3d b = path.vertex(i + 1).cast<double>();
    const Eigen::Vector3d xd = x.cast<double>();
    const Eigen::Vector3d d = b - a;
    double t = (xd - a).dot(d) / d.squaredNorm();
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    const double dist = (xd - (a + t * d)).norm();
    if (dist < second) second = dist;
  }
  *second_best = second;
  return best;
}

template <std::size_t N>
void random_polyline(vf::PathBuffer<N>& path, vf_test::Rng& rng, std::size_t count, float step) {
  path.clear();
  Vec3 p = rng.vec3(-0.01F, 0.01F);
  while (path.size() < count) {
    const Vec3 d = rng.vec3(-step, step);
    p += d;
    (void)path.append(p);
  }
}

// Updates with the tool held at x until the tracker certifies an answer;
// the ticks it took (1 when the first update is certified).
template <std::size_t N>
std::size_t ticks_to_acquire(vf::ClosestPointTrackerBuffer<N>& tracker, const vf::Path& path, const Vec3& x,
                             vf::ClosestPoint* cp) {
  for (std::size_t ticks = 1; ticks <= 10 * vf::reacquire_tick_bound(N); ++ticks) {
    *cp = tracker.update(path, x);
    if (cp->valid) return ticks;
    CHECK_TRUE(cp->acquiring);
  }
  FAIL("the tracker never certified an answer");
  return 0;
}

template <std::size_t N>
void dense_sine(vf::PathBuffer<N>& path, std::size_t vertices) {
  path.clear();
  for (std::size_t i = 0; i < vertices; ++i) {
    const float x = 0.1F * static_cast<float>(i) / static_cast<float>(vertices - 1);
    (void)path.append(Vec3(x, 0.01F * std::sin(6.2831853F * x / 0.05F), 0));
  }
}

// The 4,096-vertex path and tracker (about 70 KiB) live outside the stack,
// which on the target board is 32 KiB; each test clears and resets them.
vf::PathBuffer<4096> g_path_4096;
vf::ClosestPointTrackerBuffer<4096> g_tracker_4096;

constexpr std::size_t kDenseCapacity = 4096;

struct DensePath {
  vf::PathBuffer<kDenseCapacity>& path;
  vf::ClosestPointTrackerBuffer<kDenseCapacity>& tracker;
};

// The dense sine at full capacity (4,096 vertices over 0.1 m, 24 um apart)
// and a tracker reset on it.
DensePath dense_path_and_tracker() {
  dense_sine(g_path_4096, kDenseCapacity);
  g_tracker_4096.reset();
  return {g_path_4096, g_tracker_4096};
}

// How much farther than segment `nearest` the nearest segment not adjacent
// to it is (in float, so that it is cheap on the target too).
float non_adjacent_margin_m(const vf::Path& path, const Vec3& x, std::size_t nearest) {
  float second2 = 1e30F;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (i + 1 >= nearest && i <= nearest + 1) continue;
    const float d2 = vf::nearest_on_segment(path.vertex(i), path.vertex(i + 1), x).distance2;
    if (d2 < second2) second2 = d2;
  }
  const float best2 = vf::nearest_on_segment(path.vertex(nearest), path.vertex(nearest + 1), x).distance2;
  return std::sqrt(second2) - std::sqrt(best2);
}

// Walks the tool by `walk` (a callable giving the tick's position) and
// counts the certified answers, every `stride`-th tick, that differ from the
// global search's (segment and distance) wherever the nearest non-adjacent
// segment is farther by more than 1 nm; *compared counts the answers
// compared, and *acquiring the ticks without one.
template <std::size_t N, class Walk>
int tracker_errors(vf::ClosestPointTrackerBuffer<N>& tracker, const vf::Path& path, int ticks, int stride, Walk walk,
                   int* compared, int* acquiring) {
  int errors = 0;
  for (int t = 0; t < ticks; ++t) {
    const Vec3 x = walk(t);
    const vf::ClosestPoint cp = tracker.update(path, x);
    if (!cp.valid) {
      ++*acquiring;
      continue;
    }
    if (t % stride != 0) continue;
    const vf::ClosestPoint global = vf::closest_point_global(path, x);
    if (non_adjacent_margin_m(path, x, global.segment) < 1e-9F) continue;
    // Neighbours at the same distance tie at their shared vertex.
    const bool adjacent_tie = global.distance_m == cp.distance_m &&
                              (global.segment + 1 == cp.segment || cp.segment + 1 == global.segment);
    if (!adjacent_tie && (global.segment != cp.segment || !(global.distance_m == cp.distance_m))) {
      if (errors < 5) {
        std::printf("\n  tick %d: segment %u at %.9g m, the global search's %u at %.9g m", t,
                    static_cast<unsigned>(cp.segment), static_cast<double>(cp.distance_m),
                    static_cast<unsigned>(global.segment), static_cast<double>(global.distance_m));
      }
      ++errors;
    }
    ++*compared;
  }
  return errors;
}

}  // namespace

TEST_GROUP(ClosestPoint){};

TEST(ClosestPoint, testThatGlobalSearchEqualsBruteForceOnRandomPolylines) {
  vf_test::Rng rng(11);
  vf::PathBuffer<256> path;
  for (int trial = 0; trial < 50; ++trial) {
    random_polyline(path, rng, 2 + static_cast<std::size_t>(trial) * 5, 0.01F);
    for (int q = 0; q < 100; ++q) {
      const Vec3 x = rng.vec3(-0.05F, 0.05F);
      double second = 0;
      const double expected = brute_force_distance(path, x, &second);
      const vf::ClosestPoint cp = vf::closest_point_global(path, x);
      CHECK_TRUE(cp.valid);
      DOUBLES_EQUAL(expected, static_cast<double>(cp.distance_m), 1e-6 * (1 + expected));
      DOUBLES_EQUAL(static_cast<double>(cp.distance_m),
                    static_cast<double>((cp.point - x).norm()), 1e-6);
    }
  }
}

// Random walks and random jumps: the tracker equals brute force wherever the
// minimiser is unique (paper-notes, Resolved closest point).
TEST(ClosestPoint, testThatResolvedTrackerIsExactWheneverMinimiserIsUnique) {
  vf_test::Rng rng(12);
  vf::PathBuffer<512> path;
  vf::ClosestPointTrackerBuffer<512> tracker;
  int compared = 0;
  // Segments measured in a tick from a rebuild of the bounds (start-up, a
  // jump) to the first certified answer.
  std::size_t most_measured_acquiring = 0;
  for (int trial = 0; trial < 10; ++trial) {
    random_polyline(path, rng, 64 + static_cast<std::size_t>(trial) * 40, 0.004F);
    tracker.reset();
    Vec3 x = path.vertex(0);
    bool reacquiring = false;
    for (int tick = 0; tick < 1500; ++tick) {
      if (rng.uniform(0, 1) < 0.02F) {
        x = rng.vec3(-0.05F, 0.05F);  // a jump
      } else {
        const Vec3 d = rng.vec3(-0.0005F, 0.0005F);
        x += d;
      }
      const vf::TrackerStats tick_start = tracker.stats();
      const vf::ClosestPoint cp = tracker.update(path, x);
      const std::size_t measured = tracker.stats().segments_measured - tick_start.segments_measured;
      if (tracker.stats().acquisitions != tick_start.acquisitions) reacquiring = true;
      if (reacquiring && measured > most_measured_acquiring) most_measured_acquiring = measured;
      if (cp.valid) reacquiring = false;
      if (!cp.valid) {
        CHECK_TRUE(cp.acquiring);
        continue;
      }
      double second = 0;
      const double expected = brute_force_distance(path, x, &second);
      if (second - expected < 1e-6) continue;  // not unique at float resolution
      DOUBLES_EQUAL(expected, static_cast<double>(cp.distance_m), 1e-6 * (1 + expected));
      ++compared;
    }
  }
  std::printf("\n  random walk: %d ticks compared with brute force, %u acquiring, at most %zu segments measured in a tick re-acquiring\n",
              compared, static_cast<unsigned>(tracker.stats().acquiring_ticks), most_measured_acquiring);
  // Steps of up to 0.87 mm per tick (58 times v_max at 1 kHz) and a jump
  // every 50 ticks: bounded work per tick leaves about a fifth of the ticks
  // acquiring (hard fixtures hold, soft ones go isotropic at c_tau).
  CHECK_TRUE(compared > 11000);
  CHECK_TRUE(tracker.stats().acquiring_ticks < 15000 / 4);
  // One block's segments and a few of home's at most (besides the window's).
  CHECK_TRUE(most_measured_acquiring <= vf::kSegmentsPerBlock + vf::ClosestPointTracker::kMaxHomeMeasurementsBesideAScan);
}

// A hairpin: two legs 2 mm apart joined by a U-turn. Moving along the path,
// s_hat advances continuously and never hops to the other leg.
TEST(ClosestPoint, testThatResolvedClosestPointStaysContinuousAlongHairpin) {
  vf::PathBuffer<1024> path;
  const float leg = 0.05F, gap = 0.002F;
  for (int i = 0; i <= 400; ++i) (void)path.append(Vec3(leg * static_cast<float>(i) / 400.0F, 0, 0));
  for (int i = 1; i < 40; ++i) {
    const float a = 3.14159265F * static_cast<float>(i) / 40.0F;
    (void)path.append(Vec3(leg + 0.5F * gap * std::sin(a), 0.5F * gap * (1 - std::cos(a)), 0));
  }
  for (int i = 0; i <= 400; ++i) (void)path.append(Vec3(leg * static_cast<float>(400 - i) / 400.0F, gap, 0));
  vf::ClosestPointTrackerBuffer<1024> tracker;
  Real last_s = -1;
  const Real step_s = 1e-5F;
  for (Real s = 0; s < path.length_m(); s += step_s) {
    // The tool wobbles 0.6 mm off the path, toward the other leg half the time.
    const Vec3 on = path.point_at(s);
    const Vec3 toward_other = Vec3(0, on.y() < 0.5F * gap ? 1.0F : -1.0F, 0);
    const Vec3 x = on + 0.0006F * std::sin(s * 2000.0F) * toward_other;
    const vf::ClosestPoint cp = tracker.update(path, x);
    if (!cp.valid) continue;
    if (last_s >= 0) CHECK_TRUE(std::fabs(cp.s_m - last_s) < 0.002F);
    last_s = cp.s_m;
  }
  CHECK_TRUE(last_s > path.length_m() - 0.001F);
  // Only start-up went without an answer.
  CHECK_EQUAL(1U, tracker.stats().acquisitions);
  CHECK_TRUE(tracker.stats().acquiring_ticks <= vf::reacquire_tick_bound(1024));
}

TEST(ClosestPoint, testThatTrackerCostPerTickIsBoundedAlongPath) {
  vf::PathBuffer<4096>& path = g_path_4096;
  path.clear();
  for (int i = 0; i < 4096; ++i) {
    const float x = 0.07F * static_cast<float>(i) / 4095.0F;
    (void)path.append(Vec3(x, 0.035F * std::sin(6.2831853F * x / 0.07F), 0));
  }
  vf::ClosestPointTrackerBuffer<4096>& tracker = g_tracker_4096;
  tracker.reset();
  const vf::TrackerStats start = tracker.stats();
  int ticks = 0;
  for (Real s = 0; s < path.length_m(); s += 1e-5F, ++ticks) {
    (void)tracker.update(path, path.point_at(s) + Vec3(0, 0.0003F, 0));
  }
  CHECK_EQUAL(1U, tracker.stats().acquisitions - start.acquisitions);
  CHECK_TRUE(tracker.stats().acquiring_ticks - start.acquiring_ticks <= vf::reacquire_tick_bound(4096));
  // The work per tick, in segment measurements (a block's bound counts as
  // one): the segment of s_hat, the segments a descent measures toward a
  // falling distance, the segments of blocks searched that their chord's
  // bound leaves in reach, and block bounds. The path is dense (17 um
  // between vertices, the tool 0.3 mm off), so that the one-segment fast
  // path mostly fails and the neighbours' bounds run out every tick or two;
  // runs bound home and its neighbours without a search, and measuring each
  // block searched whole would be about 9.
  const vf::TrackerStats& now = tracker.stats();
  const double segments = static_cast<double>(ticks) +
                          static_cast<double>(now.segments_measured - start.segments_measured) +
                          static_cast<double>(now.block_checks - start.block_checks);
  std::printf("\n  tracker work along a dense path: %.2f segments per tick (%.2f block searches)\n", segments / ticks,
              static_cast<double>(now.window_scans - start.window_scans + now.block_scans - start.block_scans) / ticks);
  CHECK_TRUE(segments / ticks < 2.0);
  CHECK_TRUE(now.window_scans - start.window_scans + now.block_scans - start.block_scans < static_cast<unsigned>(ticks) / 50);
}

// The tool goes along a dense 4,096-vertex path and back until it has
// travelled over 0.75 m: T is rebased at least twice, each rebase spread over
// at most rebase_tick_bound(4096) ticks of kRebaseNodesPerTick nodes, and the
// answer during and after it equals the global search's.
TEST(ClosestPoint, testThatARebaseIsSpreadOverTicksAndKeepsTheAnswerExact) {
  constexpr std::size_t kCapacity = kDenseCapacity;
  auto [path, tracker] = dense_path_and_tracker();
  const vf::TrackerStats start = tracker.stats();
  std::size_t rebase_ticks = 0;
  std::size_t longest_rebase = 0;
  int compared = 0;
  const int ticks = 3 * 2 * 9000;  // 10 um per tick, 90 mm each way
  for (int t = 0; t < ticks; ++t) {
    const int phase = t % 18000;
    const float along = 0.005F + 1e-5F * static_cast<float>(phase < 9000 ? phase : 18000 - phase);
    const Vec3 x(along, 0.01F * std::sin(6.2831853F * along / 0.05F) + 0.0002F, 0);
    const vf::ClosestPoint cp = tracker.update(path, x);
    rebase_ticks = tracker.rebasing() ? rebase_ticks + 1 : 0;
    if (rebase_ticks > longest_rebase) longest_rebase = rebase_ticks;
    if (!cp.valid || (t % 50 != 0 && !tracker.rebasing())) continue;
    const vf::ClosestPoint global = vf::closest_point_global(path, x);
    CHECK_EQUAL(global.segment, cp.segment);
    CHECK_TRUE(global.distance_m == cp.distance_m);
    ++compared;
  }
  std::printf("\n  rebases: %u, the longest over %zu ticks (bound %zu), %d ticks compared\n",
              static_cast<unsigned>(tracker.stats().rebases - start.rebases), longest_rebase, vf::rebase_tick_bound(kCapacity),
              compared);
  CHECK_TRUE(tracker.stats().rebases - start.rebases >= 2);
  CHECK_TRUE(longest_rebase >= 2);  // spread, not done in one tick
  CHECK_TRUE(longest_rebase <= vf::rebase_tick_bound(kCapacity));
  CHECK_EQUAL(1U, tracker.stats().acquisitions - start.acquisitions);
}

// The tool beside the dense 4,096-vertex path, 0.2 to 3 mm off it in a
// random direction, moving 1 to 20 um a tick along it, back and forth: once
// certified, no tick is `acquiring`, and every 10th answer equals the global
// search's (segment and distance).
TEST(ClosestPoint, testThatTheTrackerIsExactBesideADensePath) {
  auto [path, tracker] = dense_path_and_tracker();
  const vf::TrackerStats start = tracker.stats();
  vf_test::Rng rng(41);
  float along = 0.01F;
  float direction = 1;
  float offset_m = 0.0017F;
  float angle = 0;
  bool certified = false;
  int acquiring_after_certified = 0;
  int errors = 0;
  int compared = 0;
  for (int t = 0; t < 20000; ++t) {
    along += direction * rng.uniform(1e-6F, 20e-6F);
    if (along > 0.09F || along < 0.01F) direction = -direction;
    offset_m += rng.uniform(-2e-6F, 2e-6F);
    offset_m = offset_m < 0.0002F ? 0.0002F : (offset_m > 0.003F ? 0.003F : offset_m);
    angle += rng.uniform(-0.002F, 0.002F);
    const Vec3 on_path(along, 0.01F * std::sin(6.2831853F * along / 0.05F), 0);
    const Vec3 x = on_path + offset_m * Vec3(0, std::cos(angle), std::sin(angle));
    const vf::ClosestPoint cp = tracker.update(path, x);
    if (cp.valid) certified = true;
    if (certified && !cp.valid) ++acquiring_after_certified;
    if (!cp.valid || t % 10 != 0) continue;
    const vf::ClosestPoint global = vf::closest_point_global(path, x);
    // Neighbours at the same distance tie at their shared vertex.
    const bool adjacent_tie = global.distance_m == cp.distance_m &&
                              (global.segment + 1 == cp.segment || cp.segment + 1 == global.segment);
    if (!adjacent_tie && (global.segment != cp.segment || !(global.distance_m == cp.distance_m))) { ++errors; std::printf("ERR t=%d seg %zu vs %zu d %.9g vs %.9g\n", t, cp.segment, global.segment, (double)cp.distance_m, (double)global.distance_m); }
    ++compared;
  }
  std::printf("\n  beside a dense path: %d answers compared, %d errors, %d acquiring ticks after the first answer\n",
              compared, errors, acquiring_after_certified);
  CHECK_TRUE(compared > 1900);
  CHECK_EQUAL(0, errors);
  CHECK_EQUAL(0, acquiring_after_certified);
  CHECK_EQUAL(1U, tracker.stats().acquisitions - start.acquisitions);
}

TEST(ClosestPoint, testThatTrackerFollowsAppendedVertices) {
  vf::PathBuffer<128> path;
  vf::ClosestPointTrackerBuffer<128> tracker;
  (void)path.append(Vec3(0, 0, 0));
  (void)path.append(Vec3(0.001F, 0, 0));
  vf::ClosestPoint first;
  (void)ticks_to_acquire(tracker, path, Vec3(0.0005F, 0.0001F, 0), &first);
  for (int i = 2; i < 100; ++i) {
    (void)path.append(Vec3(0.001F * static_cast<float>(i), 0, 0));
    const Vec3 x(0.001F * static_cast<float>(i) - 0.0002F, 0.0001F, 0);
    const vf::ClosestPoint cp = tracker.update(path, x);
    CHECK_TRUE(cp.valid);
    DOUBLES_EQUAL(static_cast<double>(x.x()), static_cast<double>(cp.point.x()), 1e-7);
  }
}

TEST(ClosestPoint, testThatPathRefusesBadVertices) {
  vf::PathBuffer<3> path;
  CHECK_TRUE(path.append(Vec3(0, 0, 0)) == vf::PathAppend::Ok);
  CHECK_TRUE(path.append(Vec3(0, 0, 0)) == vf::PathAppend::Duplicate);
  CHECK_TRUE(path.append(Vec3(std::nanf(""), 0, 0)) == vf::PathAppend::NotFinite);
  CHECK_TRUE(path.append(Vec3(1, 0, 0)) == vf::PathAppend::Ok);
  CHECK_TRUE(path.append(Vec3(2, 0, 0)) == vf::PathAppend::Ok);
  CHECK_TRUE(path.append(Vec3(3, 0, 0)) == vf::PathAppend::Full);
  DOUBLES_EQUAL(2.0, static_cast<double>(path.length_m()), 0);
}

TEST(ClosestPoint, testThatEmptyPathOrNaNPositionIsInvalid) {
  vf::PathBuffer<8> path;
  vf::ClosestPointTrackerBuffer<8> tracker;
  CHECK_FALSE(tracker.update(path, Vec3::Zero()).valid);
  (void)path.append(Vec3(0, 0, 0));
  (void)path.append(Vec3(1, 0, 0));
  CHECK_FALSE(tracker.update(path, Vec3(std::nanf(""), 0, 0)).valid);
  CHECK_FALSE(tracker.update(path, Vec3(std::nanf(""), 0, 0)).acquiring);
  vf::ClosestPoint cp;
  CHECK_TRUE(ticks_to_acquire(tracker, path, Vec3(0.5F, 1, 0), &cp) <= vf::reacquire_tick_bound(8));
}

// In the wedge outside a corner two neighbouring segments tie exactly (both
// clamp to the shared vertex). The tracker must break that tie like the global
// search (lower index), wherever its window or blocks start, or the tangent
// of eq. (11) would depend on the tracker's history.
TEST(ClosestPoint, testThatTrackerBreaksCornerTiesLikeGlobalSearch) {
  vf_test::Rng rng(5);
  int ticks = 0;
  for (int trial = 0; trial < 200; ++trial) {
    vf::PathBuffer<256> path;
    vf::ClosestPointTrackerBuffer<256> tracker;
    random_polyline(path, rng, 3 + static_cast<std::size_t>(trial), 0.01F);
    for (int t = 0; t < 50; ++t, ++ticks) {
      const Vec3 x = rng.vec3(-0.06F, 0.06F);
      vf::ClosestPoint tracked;
      CHECK_TRUE(ticks_to_acquire(tracker, path, x, &tracked) <= vf::reacquire_tick_bound(256));
      const vf::ClosestPoint global = vf::closest_point_global(path, x);
      CHECK_EQUAL(global.segment, tracked.segment);
      CHECK_TRUE(global.distance_m == tracked.distance_m);
    }
  }
  CHECK_EQUAL(10000, ticks);
}

// The stated bound at full capacity, in the worst case for it: the tool at
// the centre of a circle, where every block is about equally near and none
// can be cleared by its capsule, so the ticks clear blocks a few at a time.
TEST(ClosestPoint, testThatAcquisitionAtFullCapacityTakesAtMostTheStatedTicks) {
  constexpr std::size_t kCapacity = 4096;
  vf::PathBuffer<kCapacity>& path = g_path_4096;
  path.clear();
  for (std::size_t i = 0; i < kCapacity; ++i) {
    const float a = 6.2831853F * static_cast<float>(i) / static_cast<float>(kCapacity);
    (void)path.append(Vec3(0.01F * std::cos(a), 0.01F * std::sin(a), 0));
  }
  vf::ClosestPointTrackerBuffer<kCapacity>& tracker = g_tracker_4096;
  tracker.reset();
  vf::ClosestPoint cp;
  const std::size_t ticks = ticks_to_acquire(tracker, path, Vec3(0, 0, 0.0001F), &cp);
  std::printf("\n  acquisition at the centre of a 4,096-vertex circle: %zu ticks (bound %zu)\n", ticks,
              vf::reacquire_tick_bound(kCapacity));
  CHECK_TRUE(ticks <= vf::reacquire_tick_bound(kCapacity));
  CHECK_TRUE(ticks > vf::reacquire_tick_bound(kCapacity) / 2);  // it is the worst case
  CHECK_TRUE(std::fabs(cp.distance_m - vf::closest_point_global(path, Vec3(0, 0, 0.0001F)).distance_m) < 1e-7F);
}

// A 20 mm jump of the tool along a dense path: the window's answer is no
// longer certified, the tracker says so at once, and within the bound it
// holds the global minimiser again. No tick does more than the per-tick
// budget of block checks and block scans.
TEST(ClosestPoint, testThatAJumpIsReacquiredWithinTheBoundAndBudget) {
  constexpr std::size_t kCapacity = kDenseCapacity;
  auto [path, tracker] = dense_path_and_tracker();
  const Vec3 off(0, -0.0017F, 0);  // as far off as the tool of vf-bench's dense tube: many blocks nearly as near
  vf::ClosestPoint cp;
  (void)ticks_to_acquire(tracker, path, path.point_at(0.01F) + off, &cp);
  const Vec3 jumped = path.point_at(0.01F) + off + Vec3(0.02F, 0, 0);
  // Until it certifies an answer, no tick checks more than the re-acquiring
  // budget of capsules (the tracking budget is twice that). The tool creeps
  // on at 2 um a tick, so that the keys fall below the answer and are checked.
  // Nor does it measure the segments of more than one block, and a few of
  // home's, beside the window's.
  std::size_t ticks = 0;
  std::size_t most_checks = 0;
  std::size_t most_measured = 0;
  Vec3 x = jumped;
  do {
    const vf::TrackerStats tick_start = tracker.stats();
    x = jumped + Vec3(2e-6F * static_cast<float>(ticks), 0, 0);
    cp = tracker.update(path, x);
    ++ticks;
    const std::size_t checks = tracker.stats().block_checks - tick_start.block_checks;
    if (checks > most_checks) most_checks = checks;
    const std::size_t measured = tracker.stats().segments_measured - tick_start.segments_measured;
    if (measured > most_measured) most_measured = measured;
  } while (!cp.valid && ticks <= vf::reacquire_tick_bound(kCapacity));
  std::printf("\n  a 20 mm jump on a dense 4,096-vertex path: re-acquired in %zu ticks, at most %zu capsule checks and %zu segments a tick\n",
              ticks, most_checks, most_measured);
  CHECK_TRUE(most_checks <= vf::ClosestPointTracker::kMaxBlockChecksPerAcquiringTick);
  CHECK_TRUE(most_measured <= vf::kSegmentsPerBlock + vf::ClosestPointTracker::kMaxHomeMeasurementsBesideAScan);
  CHECK_TRUE(ticks > 1);
  CHECK_TRUE(ticks <= vf::reacquire_tick_bound(kCapacity));
  const vf::ClosestPoint global = vf::closest_point_global(path, x);
  CHECK_EQUAL(global.segment, cp.segment);
  CHECK_TRUE(global.distance_m == cp.distance_m);
  // Walk on from there, checking the per-tick work.
  vf::TrackerStats before = tracker.stats();
  for (int t = 0; t < 5000; ++t) {
    const float along = jumped.x() + 1e-5F * static_cast<float>(t);
    (void)tracker.update(path, Vec3(along, 0.01F * std::sin(6.2831853F * along / 0.05F) + 0.0002F, 0));
    const vf::TrackerStats& now = tracker.stats();
    CHECK_TRUE(now.block_checks - before.block_checks <= vf::ClosestPointTracker::kMaxBlockChecksPerTick);
    CHECK_TRUE(now.block_scans - before.block_scans <= vf::ClosestPointTracker::kMaxBlockScansPerTick);
    before = now;
  }
}

// While the tracker acquires, a hard tube commands no motion (D = 0, c_tau = 0)
// and a soft curve is isotropic at c_tau: the documented safe reference.
TEST(ClosestPoint, testThatFixturesHoldOrGoIsotropicSlowWhileAcquiring) {
  constexpr std::size_t kCapacity = kDenseCapacity;
  auto [path, tracker] = dense_path_and_tracker();
  vf::FixtureConfig tube;
  tube.kind = vf::FixtureKind::Tube;
  tube.admittance = {0.005F, 0.0F};
  tube.scaling.v_max = 0.015F;
  vf::VirtualFixture hard(tube, &path, &tracker);
  const vf::FixtureInput in{path.point_at(0.02F) + Vec3(0, 0.0002F, 0), Vec3(2.0F, 0.4F, 0.1F)};
  vf::FixtureOutput out = hard.step(in);
  CHECK_TRUE(out.mode == vf::Mode::Degenerate);
  CHECK_TRUE(out.v == Vec3::Zero());
  int ticks = 1;
  while (out.mode == vf::Mode::Degenerate && ticks < 100) {
    out = hard.step(in);
    ++ticks;
  }
  CHECK_TRUE(out.mode == vf::Mode::Tube);
  CHECK_TRUE(static_cast<std::size_t>(ticks) <= vf::reacquire_tick_bound(kCapacity));

  vf::FixtureConfig curve = tube;
  curve.kind = vf::FixtureKind::Curve;
  curve.admittance.c_tau = 0.3F;
  curve.k_d = 300;
  vf::VirtualFixture soft(curve, &path, &tracker);
  soft.reset();
  out = soft.step(in);
  CHECK_TRUE(out.mode == vf::Mode::Degenerate);
  // Along f (the scaling of eqs. (31)-(32) may shorten it), never faster
  // than c c_tau |f|.
  const Vec3 isotropic = curve.admittance.c * curve.admittance.c_tau * in.f;
  CHECK_TRUE(out.v.norm() > 0);
  CHECK_TRUE(out.v.cross(in.f).norm() < 1e-6F * out.v.norm() * in.f.norm());
  CHECK_TRUE(out.v.dot(in.f) > 0);
  CHECK_TRUE(out.v.norm() <= isotropic.norm() * 1.000001F);
}

// A tool that holds still is never told `acquiring` once its answer is
// certified, across rebases of T. Jagged paths (1 cm steps) and points
// anywhere in a 12 cm cube, as vfsim law and vfsim field visit them: the
// answer is often a vertex that two blocks share, so that the block beside
// the window ties the answer, and T passes kRebaseTravel_m every few points,
// so that rebases start while the tool stands.
TEST(ClosestPoint, testThatAStationaryToolIsNeverAcquiringAcrossRebases) {
  vf_test::Rng rng(21);
  // The capacity of vfsim's paths: a rebase takes rebase_tick_bound(1024) = 4 ticks.
  vf::PathBuffer<1024> path;
  vf::ClosestPointTrackerBuffer<1024> tracker;
  int stationary_acquiring = 0;
  int updates = 0;
  for (int trial = 0; trial < 60; ++trial) {
    random_polyline(path, rng, 20 + static_cast<std::size_t>(trial) * 3, 0.01F);
    tracker.reset();
    for (int p = 0; p < 200; ++p) {
      const Vec3 x = rng.vec3(-0.06F, 0.06F);
      vf::ClosestPoint cp;
      (void)ticks_to_acquire(tracker, path, x, &cp);
      for (int again = 0; again < 3; ++again, ++updates) {
        const vf::ClosestPoint still = tracker.update(path, x);
        if (!still.valid) {
          ++stationary_acquiring;
          continue;
        }
        CHECK_EQUAL(cp.segment, still.segment);
        CHECK_TRUE(cp.distance_m == still.distance_m);
      }
    }
  }
  std::printf("\n  a standing tool after a certified answer: %d of %d updates acquiring, %u rebases\n",
              stationary_acquiring, updates, static_cast<unsigned>(tracker.stats().rebases));
  CHECK_TRUE(tracker.stats().rebases > 1000);
  CHECK_EQUAL(0, stationary_acquiring);
}

// A serpentine of 24 um segments in rows 0.1 mm apart: the blocks beside
// home along the path are the ring's, while the rows above and below, as
// near or nearer, are far along it and found through the tree. The tool
// wanders across the rows; every answer equals the global search's.
TEST(ClosestPoint, testThatTheTrackerIsExactBesideASerpentine) {
  vf::PathBuffer<4096>& path = g_path_4096;
  path.clear();
  constexpr int kPerRow = 80;  // 1.9 mm rows
  for (int i = 0; i < 4096; ++i) {
    const int row = i / kPerRow;
    const int k = i % kPerRow;
    const float along = 24e-6F * static_cast<float>(row % 2 == 0 ? k : kPerRow - 1 - k);
    (void)path.append(Vec3(along, 1e-4F * static_cast<float>(row) + 1e-6F * static_cast<float>(k % 3), 0));
  }
  vf::ClosestPointTrackerBuffer<4096>& tracker = g_tracker_4096;
  tracker.reset();
  vf_test::Rng rng(77);
  Vec3 x(0.0009F, 0.002F, 0.00005F);
  vf::ClosestPoint first;
  (void)ticks_to_acquire(tracker, path, x, &first);
  int compared = 0;
  int acquiring = 0;
  const int errors = tracker_errors(tracker, path, 6000, 5, [&](int) {
    x += rng.vec3(-5e-6F, 5e-6F);
    x.x() = x.x() < 0 ? 0 : (x.x() > 0.0019F ? 0.0019F : x.x());
    x.y() = x.y() < 0 ? 0 : (x.y() > 0.005F ? 0.005F : x.y());
    return x;
  }, &compared, &acquiring);
  std::printf("\n  beside a serpentine: %d answers compared, %d errors, %d ticks acquiring\n", compared, errors,
              acquiring);
  CHECK_TRUE(compared > 1000);
  CHECK_EQUAL(0, errors);
}

// Blocks that close on themselves (a chord of zero length: the chord's
// bound rules out nothing, so every segment is measured), beside the tool.
TEST(ClosestPoint, testThatTheTrackerIsExactOnBlocksThatCloseOnThemselves) {
  vf::PathBuffer<1024> path;
  vf::ClosestPointTrackerBuffer<1024> tracker;
  // Every other block a loop of 8 segments back to its start; the blocks
  // between step 0.4 mm along x.
  const Vec3 loop[8] = {Vec3(1e-4F, 0, 0),      Vec3(2e-4F, 1e-4F, 0),  Vec3(2e-4F, 2e-4F, 0),
                        Vec3(1e-4F, 3e-4F, 0),  Vec3(0, 3e-4F, 1e-4F),  Vec3(-1e-4F, 2e-4F, 0),
                        Vec3(-1e-4F, 1e-4F, 0), Vec3(0, 0, 0)};
  (void)path.append(Vec3(0, 0, 0));
  for (int k = 0; k < 60; ++k) {
    const Vec3 origin(4e-4F * static_cast<float>(k), 0, 0);
    for (const Vec3& v : loop) (void)path.append(origin + v);
    for (int i = 1; i <= 8; ++i) (void)path.append(origin + Vec3(5e-5F * static_cast<float>(i), 0, 0));
  }
  CHECK_EQUAL(961U, path.size());
  CHECK_TRUE(path.vertex(8) == path.vertex(0));  // block 0 closes on itself
  vf_test::Rng rng(5);
  Vec3 x(0.01F, 1.5e-4F, 2e-4F);
  vf::ClosestPoint first;
  (void)ticks_to_acquire(tracker, path, x, &first);
  int compared = 0;
  int acquiring = 0;
  const int errors = tracker_errors(tracker, path, 4000, 2, [&](int) {
    x += rng.vec3(-5e-6F, 5e-6F);
    x.x() = x.x() < 0 ? 0 : (x.x() > 0.048F ? 0.048F : x.x());
    return x;
  }, &compared, &acquiring);
  std::printf("\n  on self-closing blocks: %d answers compared, %d errors, %d ticks acquiring\n", compared, errors,
              acquiring);
  CHECK_TRUE(compared > 1900);
  CHECK_EQUAL(0, errors);
}

// The tool far from the dense sine (3 to 12 mm, about its centres of
// curvature), where a block's chord rules out fewer segments; and a path
// growing at its end beside the tool, where the blocks appended are the
// ring's.
TEST(ClosestPoint, testThatTheTrackerIsExactFarFromADensePathAndAsItGrows) {
  auto [path, tracker] = dense_path_and_tracker();
  vf_test::Rng rng(19);
  float along = 0.02F;
  float offset_m = 0.003F;
  int compared = 0;
  int acquiring = 0;
  int errors = tracker_errors(tracker, path, 4000, 4, [&](int) {
    along += rng.uniform(-5e-6F, 15e-6F);
    offset_m += rng.uniform(-10e-6F, 12e-6F);
    offset_m = offset_m < 0.003F ? 0.003F : (offset_m > 0.012F ? 0.012F : offset_m);
    return Vec3(along, 0.01F * std::sin(6.2831853F * along / 0.05F) - offset_m, 0.0005F);
  }, &compared, &acquiring);
  CHECK_TRUE(compared > 900);

  vf::PathBuffer<1024> growing;
  vf::ClosestPointTrackerBuffer<1024> growing_tracker;
  (void)growing.append(Vec3(0, 0, 0));
  int growing_compared = 0;
  errors += tracker_errors(growing_tracker, growing, 1000, 1, [&](int t) {
    const float x = 24e-6F * static_cast<float>(t + 1);
    (void)growing.append(Vec3(x, 0.01F * std::sin(6.2831853F * x / 0.05F), 0));
    return Vec3(x - 0.0002F, 0.01F * std::sin(6.2831853F * x / 0.05F) + 0.0015F, 0.0002F);
  }, &growing_compared, &acquiring);
  std::printf("\n  far from a dense path and beside a growing one: %d and %d answers compared, %d errors, %d ticks acquiring\n",
              compared, growing_compared, errors, acquiring);
  CHECK_TRUE(growing_compared > 900);
  CHECK_EQUAL(0, errors);
}

// A block's turn radius bounds rho_j = min(l_{j-1}, l_j) / |u_j - u_{j-1}|
// from below at each of its vertices, ends included: on a circle it is the
// circle's radius (within the pads), on a straight run it is huge, a corner
// at a block's first vertex belongs to both blocks, and the path's last
// vertex, which does not turn, adds nothing.
TEST(ClosestPoint, testThatABlocksTurnRadiusBoundsItsVerticesTurns) {
  vf::PathBuffer<256> path;
  constexpr float kRadius_m = 0.005F;
  for (int i = 0; i < 200; ++i) {
    const float a = 6.2831853F * static_cast<float>(i) / 200.0F;
    (void)path.append(Vec3(kRadius_m * std::cos(a), kRadius_m * std::sin(a), 0.02F));
  }
  for (std::size_t b = 0; b < path.block_count(); ++b) {
    CHECK_TRUE(path.block(b).turn_radius_m <= kRadius_m * 1.0001F);
    CHECK_TRUE(path.block(b).turn_radius_m >= kRadius_m * 0.999F);
  }

  path.clear();
  constexpr int kCorner = static_cast<int>(vf::kSegmentsPerBlock);  // block 1's first vertex
  for (int i = 0; i <= kCorner; ++i) (void)path.append(Vec3(1e-4F * static_cast<float>(i), 0, 0));
  CHECK_EQUAL(1U, path.block_count());
  CHECK_TRUE(path.block(0).turn_radius_m > 1000 * 1e-4F);  // straight, and its end does not turn
  // A right-angle corner at kCorner, the first vertex of block 1:
  // |u_k - u_{k-1}| = sqrt(2).
  const float corner_x_m = 1e-4F * static_cast<float>(kCorner);
  (void)path.append(Vec3(corner_x_m, 1e-4F, 0));
  CHECK_EQUAL(2U, path.block_count());
  const float corner_m = 1e-4F / std::sqrt(2.0F);
  CHECK_TRUE(path.block(0).turn_radius_m <= corner_m && path.block(0).turn_radius_m > 0.999F * corner_m);
  CHECK_TRUE(path.block(1).turn_radius_m <= corner_m && path.block(1).turn_radius_m > 0.999F * corner_m);
  // Going on straight adds no tighter turn.
  (void)path.append(Vec3(corner_x_m, 2e-4F, 0));
  CHECK_TRUE(path.block(1).turn_radius_m > 0.999F * corner_m);
}

// Runs (a bound on whole blocks from the blocks' turn radii, no segment
// measured) carry the tracking where the tool is nearer the path than the
// path turns, and the answers equal the global search's: on a dense circle
// of radius 5 mm (4,096 vertices, 7.3 um apart) with the tool 1 mm inside
// it, and on a circle of radius 3 mm sampled every 0.05 mm with the tool
// 1.2 mm inside (where a segment beyond the window's is nearer whenever the
// window's foot is past 0.5 + 1.8 / (2 x 3) = 0.8 of it, although its end
// vertex is well over the rounding farther), the tool moving up to 10 um a
// tick forward, then back.
// Where the tool is farther than the path turns, runs are refused (the next
// two tests).
TEST(ClosestPoint, testThatRunsCarryTheTrackingWithinTheTurnRadius) {
  vf::PathBuffer<4096>& path = g_path_4096;
  vf::ClosestPointTrackerBuffer<4096>& tracker = g_tracker_4096;
  struct Circle {
    float radius_m;
    int vertices;
    float inside_m;
  };
  for (const Circle& c : {Circle{0.005F, 4096, 0.001F}, Circle{0.003F, 360, 0.0012F}}) {
    path.clear();
    for (int i = 0; i < c.vertices; ++i) {
      const float a = 6.2831853F * 0.95F * static_cast<float>(i) / static_cast<float>(c.vertices - 1);
      (void)path.append(Vec3(c.radius_m * std::cos(a), c.radius_m * std::sin(a), 0));
    }
    tracker.reset();
    const vf::TrackerStats start = tracker.stats();
    vf_test::Rng rng(23);
    float angle = 0.3F;
    float r_m = c.radius_m - c.inside_m;
    float z_m = 0;
    int compared = 0;
    int acquiring = 0;
    const int ticks = 3000;
    const int errors = tracker_errors(tracker, path, ticks, 3, [&](int t) {
      // The foot up to 10 um a tick, forward and then back.
      angle += (t < ticks / 2 ? 1.0F : -1.0F) * rng.uniform(0.0F, 1e-5F / c.radius_m);
      r_m += rng.uniform(-1e-6F, 1e-6F);
      z_m += rng.uniform(-1e-6F, 1e-6F);
      return Vec3(r_m * std::cos(angle), r_m * std::sin(angle), z_m);
    }, &compared, &acquiring);
    const vf::TrackerStats& now = tracker.stats();
    const unsigned descents = now.window_descents - start.window_descents;
    const unsigned run_blocks = now.run_blocks - start.run_blocks;
    const int certified = ticks - acquiring;
    std::printf("\n  %.1f mm inside a circle of %.1f mm, %d vertices: %d answers compared, %d errors; %u descents in %d certified ticks, %u blocks bounded by runs",
                static_cast<double>(c.inside_m) * 1e3, static_cast<double>(c.radius_m) * 1e3, c.vertices, compared,
                errors, descents, certified, run_blocks);
    CHECK_EQUAL(0, errors);
    CHECK_TRUE(certified > ticks / 2);
    CHECK_TRUE(compared >= certified / 3);
    CHECK_TRUE(descents > static_cast<unsigned>(certified) / 2);
    CHECK_TRUE(run_blocks > static_cast<unsigned>(certified) / 4);
  }
  std::printf("\n");
}

// A run stops at a turn tighter than the tool's distance: a hairpin of
// radius 50 um joins two legs 0.1 mm apart (8 um between vertices), and the
// tool, 0.1 mm along the first leg from it, rises from 50 um below that leg
// to 100 um above it. The answer must move to the second leg when that is
// nearer, although the second leg's block beside the tool lies five blocks
// from home along the path, within a run's reach, past the hairpin.
TEST(ClosestPoint, testThatARunStopsAtATurnTighterThanTheTool) {
  vf::PathBuffer<512> path;
  vf::ClosestPointTrackerBuffer<512> tracker;
  constexpr float kSpacing_m = 8e-6F;
  constexpr float kLeg_m = 0.001F;
  constexpr float kTurnRadius_m = 5e-5F;
  for (float x = 0; x <= kLeg_m; x += kSpacing_m) (void)path.append(Vec3(x, 0, 0));
  for (int i = 1; i < 20; ++i) {
    const float a = 3.14159265F * static_cast<float>(i) / 20.0F;
    (void)path.append(Vec3(kLeg_m + kTurnRadius_m * std::sin(a), kTurnRadius_m * (1 - std::cos(a)), 0));
  }
  for (float x = kLeg_m; x >= 0; x -= kSpacing_m) (void)path.append(Vec3(x, 2 * kTurnRadius_m, 0));
  const std::size_t second_leg = static_cast<std::size_t>(kLeg_m / kSpacing_m) + 20;
  int compared = 0;
  int acquiring = 0;
  bool on_second_leg = false;
  const int errors = tracker_errors(tracker, path, 1500, 1, [&](int t) {
    const Vec3 x(kLeg_m - 0.0001F, -5e-5F + 1e-7F * static_cast<float>(t), 1e-6F);
    on_second_leg = x.y() > kTurnRadius_m;
    return x;
  }, &compared, &acquiring);
  const vf::ClosestPoint last = tracker.update(path, Vec3(kLeg_m - 0.0001F, -5e-5F + 1.5e-4F, 1e-6F));
  std::printf("\n  beside a hairpin: %d answers compared, %d errors, %d ticks acquiring\n", compared, errors, acquiring);
  CHECK_TRUE(on_second_leg);
  CHECK_TRUE(last.valid && last.segment >= second_leg);
  CHECK_TRUE(compared > 1000);
  CHECK_EQUAL(0, errors);
}

// The same within a block or two: a U-turn of two 8 um segments joins legs
// 16 um apart, and the tool, 8 to 48 um along the first leg from it, rises
// from 30 um below that leg to 30 um above it. The descent's run from the
// window must stop at the U-turn whether it lies in home or in the block
// the descent has crossed into.
TEST(ClosestPoint, testThatADescentsRunStopsAtATurnInsideABlock) {
  vf::PathBuffer<512> path;
  vf::ClosestPointTrackerBuffer<512> tracker;
  constexpr float kSpacing_m = 8e-6F;
  int errors = 0;
  int compared = 0;
  int acquiring = 0;
  for (int turn_at = 60; turn_at < 68; ++turn_at) {  // the U-turn's first vertex, at each place in a block
    path.clear();
    const float leg_m = kSpacing_m * static_cast<float>(turn_at);
    for (int i = 0; i <= turn_at; ++i) (void)path.append(Vec3(kSpacing_m * static_cast<float>(i), 0, 0));
    (void)path.append(Vec3(leg_m + kSpacing_m, kSpacing_m, 0));
    for (int i = turn_at; i >= 0; --i) (void)path.append(Vec3(kSpacing_m * static_cast<float>(i), 2 * kSpacing_m, 0));
    for (int back = 1; back <= 6; ++back) {
      tracker.reset();
      const float x_m = leg_m - kSpacing_m * static_cast<float>(back);
      errors += tracker_errors(tracker, path, 600, 1, [&](int t) {
        return Vec3(x_m, -3e-5F + 1e-7F * static_cast<float>(t), 1e-6F);
      }, &compared, &acquiring);
    }
  }
  std::printf("\n  beside a U-turn in a block: %d answers compared, %d errors, %d ticks acquiring\n", compared, errors,
              acquiring);
  CHECK_TRUE(compared > 20000);
  CHECK_EQUAL(0, errors);
}
