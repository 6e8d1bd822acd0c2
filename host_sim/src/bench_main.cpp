// vfbench: host nanoseconds per control tick of the fixture math, and the
// closest point of eq. (9) side by side with a k-d tree (nanoflann) and brute
// force. A benchmark, not a test: it measures and prints; it asserts nothing.
// The fixture cases report the median of --repeats runs; the tracker and
// nanoflann run in alternating batches (10 x --repeats each) and report the
// least ns per call of their batches, so that a loaded machine slows both
// alike and the figures are the undisturbed ones.
//   build/host/host_sim/vfbench [--ticks N] [--repeats R]
#include "vf/fixture.hpp"

#include <vf/cli_parse.hpp>

#include <nanoflann.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

namespace {

// The paper's macro path: one period of a 35 mm x 70 mm sine.
template <std::size_t N>
void sine_path(vf::PathBuffer<N>& path, std::size_t vertices) {
  path.clear();
  for (std::size_t i = 0; i < vertices; ++i) {
    const double x = 0.07 * static_cast<double>(i) / static_cast<double>(vertices - 1);
    const double y = 0.035 * std::sin(2.0 * M_PI * x / 0.07);
    (void)path.append(vf::Vec3(static_cast<float>(x), static_cast<float>(y), 0.0F));
  }
}

// Tool positions that go along the path and back (so the tracker never sees
// a jump), 0.3 mm off it, with a force that pushes along and wobbles across.
std::vector<vf::FixtureInput> inputs_along(const vf::Path& path, std::size_t count) {
  std::vector<vf::FixtureInput> in(count);
  const double length = static_cast<double>(path.length_m());
  for (std::size_t i = 0; i < count; ++i) {
    const double phase = static_cast<double>(i) / static_cast<double>(count);
    const double s = length * (phase < 0.5 ? 2 * phase : 2 - 2 * phase);
    const vf::Vec3 p = path.point_at(static_cast<float>(s));
    in[i].x_a = p + vf::Vec3(0.0F, 0.0003F, 0.0F);
    in[i].f = vf::Vec3(2.0F, static_cast<float>(0.5 * std::sin(0.01 * static_cast<double>(i))), 0.0F);
  }
  return in;
}

// Median over `repeats` runs of ns per call of `query` (which returns a
// float, summed so that the work stays observable), cycling through `in`.
template <typename Query, typename Input>
double ns_per_query(Query&& query, const std::vector<Input>& in, long ticks, int repeats) {
  std::vector<double> runs;
  float sink = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (long t = 0; t < ticks; ++t) sink += query(in[static_cast<std::size_t>(t) % in.size()]);
    const auto t1 = std::chrono::steady_clock::now();
    runs.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(ticks));
  }
  std::sort(runs.begin(), runs.end());
  if (sink == 12345.0F) std::printf(" ");
  return runs[runs.size() / 2];
}

// The two queries in alternating batches of `ticks` calls, `rounds` batches
// each, so that a load on the machine falls on both alike; the least ns per
// call of each one's batches (the batch least disturbed). Each query goes on
// through `in` where its last batch stopped, so a stateful one (the tracker)
// sees a continuous input.
template <typename QueryA, typename QueryB, typename Input>
std::pair<double, double> interleaved_min_ns(QueryA&& a, QueryB&& b, const std::vector<Input>& in, long ticks,
                                             int rounds) {
  double best_a = 1e300;
  double best_b = 1e300;
  std::size_t next_a = 0;
  std::size_t next_b = 0;
  float sink = 0;
  const auto batch = [&](auto&& query, std::size_t* next) {
    const auto t0 = std::chrono::steady_clock::now();
    for (long t = 0; t < ticks; ++t) {
      sink += query(in[*next]);
      *next = *next + 1 == in.size() ? 0 : *next + 1;
    }
    const auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(ticks);
  };
  for (int r = 0; r < rounds; ++r) {
    best_a = std::min(best_a, batch(a, &next_a));
    best_b = std::min(best_b, batch(b, &next_b));
  }
  if (sink == 12345.0F) std::printf(" ");
  return {best_a, best_b};
}

template <typename Step>
double ns_per_tick(Step&& step, const std::vector<vf::FixtureInput>& in, long ticks, int repeats) {
  return ns_per_query([&](const vf::FixtureInput& i) { return step(i).v.x(); }, in, ticks, repeats);
}

vf::FixtureConfig base_config(vf::FixtureKind kind) {
  vf::FixtureConfig cfg;
  cfg.kind = kind;
  cfg.admittance = {0.005F, 0.3F};
  cfg.scaling.s1 = 1.0F;
  cfg.scaling.s2 = 50.0F;
  cfg.scaling.kappa = 0.003F;
  cfg.scaling.v_max = 0.01F;
  cfg.k_d = 300.0F;
  cfg.target = vf::Vec3(-0.035F, 0.0F, 0.0F);
  return cfg;
}

// Tube and cone as in the paper's III-F demonstrations: a 3.4 mm wide hard
// tube (r = 1.7 mm, epsilon = r/4), and a hard cone whose wall the sine's
// inputs cross (30 degrees from (80 mm, 0) toward (-10 mm, 0)).
vf::FixtureConfig volume_config(vf::FixtureKind kind) {
  vf::FixtureConfig cfg = base_config(kind);
  cfg.admittance.c_tau = 0.0F;
  cfg.tube = {0.0017F, 0.000425F, 1};
  cfg.target = vf::Vec3(-0.01F, 0.0F, 0.0F);
  cfg.cone.start = vf::Vec3(0.08F, 0.0F, 0.0F);
  cfg.cone.alpha_deg = 30.0F;
  cfg.cone.epsilon_m = 0.0005F;
  return cfg;
}

template <std::size_t N>
double bench_curve(std::size_t vertices, long ticks, int repeats, vf::TrackerStats* stats,
                   const vf::FixtureConfig& config = base_config(vf::FixtureKind::Curve)) {
  auto path = std::make_unique<vf::PathBuffer<N>>();
  auto tracker = std::make_unique<vf::ClosestPointTrackerBuffer<N>>();
  sine_path(*path, vertices);
  const std::vector<vf::FixtureInput> in = inputs_along(*path, 200000);
  vf::VirtualFixture fixture(config, path.get(), tracker.get());
  const double ns = ns_per_tick([&](const vf::FixtureInput& i) { return fixture.step(i); }, in, ticks, repeats);
  *stats = tracker->stats();
  return ns;
}

void print_curve(const char* name, double ns, const vf::TrackerStats& st) {
  std::printf("%-22s %12.1f  acquisitions=%u acquiring_ticks=%u block_checks=%u block_scans=%u\n", name, ns,
              st.acquisitions, st.acquiring_ticks, st.block_checks, st.block_scans);
}

// --- the closest point alone, against a k-d tree --------------------------
// The path of the on-target benchmark (tests/target/bench): a sine of 10 mm
// amplitude and 50 mm period over 0.1 m.
template <std::size_t N>
void bench_sine_path(vf::PathBuffer<N>& path, std::size_t vertices) {
  path.clear();
  for (std::size_t i = 0; i < vertices; ++i) {
    const double x = 0.1 * static_cast<double>(i) / static_cast<double>(vertices - 1);
    (void)path.append(vf::Vec3(static_cast<float>(x), static_cast<float>(0.01 * std::sin(2.0 * M_PI * x / 0.05)), 0.0F));
  }
}

// nanoflann's view of the path's vertices.
struct PathVertices {
  const vf::Path* path;
  std::size_t kdtree_get_point_count() const { return path->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return path->vertex(i)[static_cast<Eigen::Index>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};
using VertexTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PathVertices>, PathVertices, 3>;

// What a user would write with a k-d tree: the nearest vertex, then the two
// segments that meet there. Not exact in general (the nearest segment need
// not touch the nearest vertex), and with no per-query bound.
float nanoflann_closest(const VertexTree& tree, const vf::Path& path, const vf::Vec3& x) {
  std::uint32_t nearest_index = 0;
  float distance2 = 0;
  tree.knnSearch(x.data(), 1, &nearest_index, &distance2);
  const std::size_t nearest = nearest_index;
  float best = std::numeric_limits<float>::infinity();
  for (std::size_t i = nearest > 0 ? nearest - 1 : 0; i <= nearest && i + 1 < path.size(); ++i) {
    const float d2 = vf::nearest_on_segment(path.vertex(i), path.vertex(i + 1), x).distance2;
    if (d2 < best) best = d2;
  }
  return best;
}

template <std::size_t N>
void compare_closest_point(const char* name, std::size_t vertices, long ticks, int repeats) {
  auto path = std::make_unique<vf::PathBuffer<N>>();
  bench_sine_path(*path, vertices);
  // 1 um per tick along the path and back, 0.2 mm beside it.
  const std::size_t steps = static_cast<std::size_t>(static_cast<double>(path->length_m()) / 1e-6);
  std::vector<vf::Vec3> tool(2 * steps);
  for (std::size_t i = 0; i < tool.size(); ++i) {
    const std::size_t k = i < steps ? i : 2 * steps - 1 - i;
    tool[i] = path->point_at(static_cast<float>(1e-6 * static_cast<double>(k))) + vf::Vec3(0.0F, 0.0002F, 0.0F);
  }
  auto tracker = std::make_unique<vf::ClosestPointTrackerBuffer<N>>();
  const PathVertices vertices_view{path.get()};
  VertexTree tree(3, vertices_view, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  // Ten alternating batches each of ticks / 10 calls; the least of each.
  const auto [tracked, kd] = interleaved_min_ns(
      [&](const vf::Vec3& x) { return tracker->update(*path, x).distance_m; },
      [&](const vf::Vec3& x) { return nanoflann_closest(tree, *path, x); }, tool, std::max(1L, ticks / 10),
      10 * repeats);
  const long brute_ticks = std::max(1L, ticks / static_cast<long>(vertices));
  const double brute = ns_per_query([&](const vf::Vec3& x) { return vf::closest_point_global(*path, x).distance_m; },
                                    tool, brute_ticks * 64, repeats);
  const vf::TrackerStats& st = tracker->stats();
  std::printf("%-28s %14.1f %14.1f %14.1f  acquiring_ticks=%u block_checks=%u block_scans=%u\n", name, tracked, kd,
              brute, st.acquiring_ticks, st.block_checks, st.block_scans);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vfbench: host ns per control tick of the fixture math"};
  long ticks = 2000000;
  int repeats = 5;
  vf::cli::conventions(app);
  app.add_option("--ticks", ticks, "Control ticks per run")->check(vf::cli::at_least(1));
  app.add_option("--repeats", repeats, "Runs per case (the median is reported)")->check(vf::cli::at_least(1));
  VF_CLI_PARSE(app, argc, argv)

  std::printf("%-22s %12s  %s\n", "case", "ns/tick", "notes");
  {
    auto path = std::make_unique<vf::PathBuffer<64>>();
    sine_path(*path, 64);
    const std::vector<vf::FixtureInput> in = inputs_along(*path, 200000);
    vf::VirtualFixture fixture(base_config(vf::FixtureKind::Target), nullptr, nullptr);
    const double ns = ns_per_tick([&](const vf::FixtureInput& i) { return fixture.step(i); }, in, ticks, repeats);
    std::printf("%-22s %12.1f\n", "target", ns);
  }
  {
    auto path = std::make_unique<vf::PathBuffer<64>>();
    sine_path(*path, 64);
    const std::vector<vf::FixtureInput> in = inputs_along(*path, 200000);
    vf::VirtualFixture fixture(base_config(vf::FixtureKind::None), nullptr, nullptr);
    const double ns = ns_per_tick([&](const vf::FixtureInput& i) { return fixture.step(i); }, in, ticks, repeats);
    std::printf("%-22s %12.1f\n", "none (eq. 6 + 31-32)", ns);
  }
  vf::TrackerStats st;
  const double c64 = bench_curve<64>(64, ticks, repeats, &st);
  print_curve("curve, 64 vertices", c64, st);
  const double c1k = bench_curve<1024>(1024, ticks, repeats, &st);
  print_curve("curve, 1024 vertices", c1k, st);
  const double c4k = bench_curve<4096>(4096, ticks, repeats, &st);
  print_curve("curve, 4096 vertices", c4k, st);
  std::printf("curve 4096/64 ratio: %.2f\n", c4k / c64);
  const double t1k = bench_curve<1024>(1024, ticks, repeats, &st, volume_config(vf::FixtureKind::Tube));
  print_curve("tube, 1024 vertices", t1k, st);
  {
    // The cone needs no path; the same inputs cross its wall and band.
    auto path = std::make_unique<vf::PathBuffer<1024>>();
    sine_path(*path, 1024);
    const std::vector<vf::FixtureInput> in = inputs_along(*path, 200000);
    vf::VirtualFixture fixture(volume_config(vf::FixtureKind::Cone), nullptr, nullptr);
    const double ns = ns_per_tick([&](const vf::FixtureInput& i) { return fixture.step(i); }, in, ticks, repeats);
    std::printf("%-22s %12.1f  (inputs of the 1024-vertex sine)\n", "cone", ns);
  }

  std::printf("\nclosest point alone, ns per query (tool about 1 um per tick along the path, 0.2 mm off it)\n");
  std::printf("%-28s %14s %14s %14s  %s\n", "path", "vfcore tracker", "nanoflann", "brute force", "tracker work");
  compare_closest_point<64>("64 vertices over 0.1 m", 64, ticks, repeats);
  compare_closest_point<1024>("1024 vertices over 0.1 m", 1024, ticks, repeats);
  compare_closest_point<4096>("4096 vertices over 0.1 m", 4096, ticks, repeats);
  return 0;
}
