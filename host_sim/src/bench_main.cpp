// vfbench: host nanoseconds per control tick of the fixture math.
// A benchmark, not a test: it measures and prints; it asserts nothing.
//   build/host/host_sim/vfbench [--ticks N] [--repeats R]
#include "vf/fixture.hpp"

#include <vf/cli_parse.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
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

template <typename Step>
double ns_per_tick(Step&& step, const std::vector<vf::FixtureInput>& in, long ticks, int repeats) {
  std::vector<double> runs;
  float sink = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (long t = 0; t < ticks; ++t) {
      const vf::FixtureOutput o = step(in[static_cast<std::size_t>(t) % in.size()]);
      sink += o.v.x();
    }
    const auto t1 = std::chrono::steady_clock::now();
    runs.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(ticks));
  }
  std::sort(runs.begin(), runs.end());
  if (sink == 12345.0F) std::printf(" ");  // keep the work observable
  return runs[runs.size() / 2];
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
  std::printf("%-22s %12.1f  global=%u sphere_checks=%u block_scans=%u\n", "curve, 64 vertices", c64,
              st.global_searches, st.block_checks, st.block_scans);
  const double c1k = bench_curve<1024>(1024, ticks, repeats, &st);
  std::printf("%-22s %12.1f  global=%u sphere_checks=%u block_scans=%u\n", "curve, 1024 vertices", c1k,
              st.global_searches, st.block_checks, st.block_scans);
  const double c4k = bench_curve<4096>(4096, ticks, repeats, &st);
  std::printf("%-22s %12.1f  global=%u sphere_checks=%u block_scans=%u\n", "curve, 4096 vertices", c4k,
              st.global_searches, st.block_checks, st.block_scans);
  std::printf("curve 4096/64 ratio: %.2f\n", c4k / c64);
  const double t1k = bench_curve<1024>(1024, ticks, repeats, &st, volume_config(vf::FixtureKind::Tube));
  std::printf("%-22s %12.1f  global=%u sphere_checks=%u block_scans=%u\n", "tube, 1024 vertices", t1k,
              st.global_searches, st.block_checks, st.block_scans);
  {
    // The cone needs no path; the same inputs cross its wall and band.
    auto path = std::make_unique<vf::PathBuffer<1024>>();
    sine_path(*path, 1024);
    const std::vector<vf::FixtureInput> in = inputs_along(*path, 200000);
    vf::VirtualFixture fixture(volume_config(vf::FixtureKind::Cone), nullptr, nullptr);
    const double ns = ns_per_tick([&](const vf::FixtureInput& i) { return fixture.step(i); }, in, ticks, repeats);
    std::printf("%-22s %12.1f  (inputs of the 1024-vertex sine)\n", "cone", ns);
  }
  return 0;
}
