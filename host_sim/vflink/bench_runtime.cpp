// vfbench_runtime: host nanoseconds per FULL control tick of the runtime:
// host link in -> sense (unwrap, calibration matrix, rotation, low-pass) ->
// vision -> fixture -> scaling -> servo (eq. (16)) -> PWM -> telemetry out,
// with the safety supervisor. A benchmark, not a test: it measures and prints
// thread CPU time per tick (median and minimum of the runs).
//   build/host/host_sim/vflink/vfbench_runtime [--ticks N] [--repeats R]
// The sim board's memory drivers replay a precomputed run (tool 0.3 mm off
// the paper's sine, pushed along it), so their cost is a few loads; its
// serial port gets a tracker measurement every 33 ticks (30 Hz at 1 kHz) and
// swallows what the runtime sends (Telemetry every 10 ticks).
#include "vf/board/sim/board.hpp"
#include "vf/parameters.hpp"
#include "vf/protocol/messages.hpp"
#include "vf/link/runtime.hpp"

#include <vf/cli_parse.hpp>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace {

constexpr std::size_t kReplayTicks = 100000;
constexpr float kCountsPerM = 1e6F;

// The precomputed run, played into the sim board's memory drivers before
// each tick (its cost is counted with the tick's, a few loads and stores).
struct Replay {
  std::vector<std::uint32_t> counts;  // 3 per tick
  std::vector<std::int32_t> codes;    // 3 per tick (fx, fy, fz)
  bool measurements = false;
  vf::protocol::MessageEncoder encoder;
  std::size_t tick = 0;

  void feed(vf::board::sim::Board& board) {
    const std::size_t k = tick % kReplayTicks;
    board.clock.set_us(1000 * static_cast<std::uint64_t>(tick));
    for (std::size_t i = 0; i < 3; ++i) board.encoders.set_count(i, counts[3 * k + i]);
    for (std::size_t i = 0; i < 3; ++i) board.force.set_code(i, codes[3 * k + i]);
    // A tracker measurement every 33 ticks (30 Hz at 1 kHz), numbered and
    // time-stamped onwards (the supervisor refuses repeats): encoding it
    // costs the benchmark about 15 ns per tick, averaged.
    if (!measurements || tick % 33 != 0) return;
    vf::protocol::TrackerMeasurement m;
    m.sequence = static_cast<std::uint32_t>(tick / 33);
    m.capture_time_us = board.clock.now_us();
    for (std::size_t i = 0; i < 3; ++i) {
      m.point[i] = static_cast<float>(static_cast<std::int32_t>(counts[3 * k + i])) / kCountsPerM;
    }
    m.point[1] -= 0.0003F;
    m.tangent[0] = 1;
    std::uint8_t wire[vf::protocol::kMaxWireFrame];
    (void)board.host_link.push_rx(wire, encoder.encode(m, wire, sizeof wire));
  }
};

std::vector<vf::Vec3> sine(std::size_t n) {
  std::vector<vf::Vec3> v;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = 0.07 * static_cast<double>(i) / static_cast<double>(n - 1);
    v.emplace_back(static_cast<float>(x), static_cast<float>(0.035 * std::sin(2 * M_PI * x / 0.07)), 0.0F);
  }
  return v;
}

void make_replay(Replay& r, const vf::Path& path, bool measurements) {
  r.counts.resize(3 * kReplayTicks);
  r.codes.resize(3 * kReplayTicks);
  r.measurements = measurements;
  const double length = static_cast<double>(path.length_m());
  for (std::size_t k = 0; k < kReplayTicks; ++k) {
    const double phase = static_cast<double>(k) / kReplayTicks;
    const double s = length * (phase < 0.5 ? 2 * phase : 2 - 2 * phase);
    const vf::Vec3 p = path.point_at(static_cast<float>(s)) + vf::Vec3(0, 0.0003F, 0);
    for (int i = 0; i < 3; ++i) r.counts[3 * k + static_cast<std::size_t>(i)] =
        static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(p(i) * kCountsPerM)));
    r.codes[3 * k + 0] = 2000;  // 2 N along x at 1 mN/code
    r.codes[3 * k + 1] = static_cast<std::int32_t>(500 * std::sin(0.01 * static_cast<double>(k)));
    r.codes[3 * k + 2] = 0;
  }
}

double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

struct Case {
  const char* name;
  vf::FixtureKind kind;
  std::size_t vertices;
  vf::runtime::VisionMode vision;
};

double run_case(const Case& c, long ticks, int repeats) {
  auto path = std::make_unique<vf::PathBuffer<4096>>();
  auto tracker = std::make_unique<vf::ClosestPointTrackerBuffer<4096>>();
  for (const vf::Vec3& p : sine(c.vertices)) (void)path->append(p);
  auto dev = std::make_unique<Replay>();
  make_replay(*dev, *path, c.vision != vf::runtime::VisionMode::Off);
  auto board = std::make_unique<vf::board::sim::Board>();
  auto runtime = std::make_unique<vf::runtime::Runtime>(board->devices(), *path, *tracker);
  vf::runtime::ControllerConfig cfg;
  for (auto& a : cfg.sensing.axis) a.counts_per_m = kCountsPerM;
  cfg.sensing.tare_samples = 1;
  cfg.telemetry_decimation = 10;
  cfg.fixture.kind = c.kind;
  cfg.fixture.admittance = {0.005F, c.kind == vf::FixtureKind::Tube ? 0.0F : 0.3F};
  cfg.fixture.scaling.v_max = 0.01F;
  cfg.fixture.k_d = 300;
  cfg.fixture.target = vf::Vec3(-0.035F, 0, 0);
  cfg.vision_mode = c.vision;
  cfg.vision_timeout_s = 0.1F;
  // The replay's positions do not follow the commands, so the supervisor
  // would (rightly) latch on them: its speed limits go to the top of their
  // ranges, and the acceleration and following-error checks to their "off"
  // values (vf/parameters.hpp). Every check still runs, and costs the same.
  cfg.safety.max_joint_speed_mps = 10;
  cfg.safety.max_velocity_mps = 10;
  cfg.safety.max_acceleration_mps2 = vf::param_info(vf::ParamKey::MaxAccelerationMps2).max;
  cfg.safety.following_error_limit_m = vf::param_info(vf::ParamKey::FollowingErrorLimitM).max;
  const vf::ConfigError e = runtime->configure(cfg);
  if (!e.ok()) {
    std::printf("%s: configuration refused: %s %s\n", c.name, e.field, e.problem);
    return -1;
  }
  (void)runtime->controller().command(vf::runtime::RunCommand::Start);
  // Thread CPU time, not wall time: on a shared machine other processes'
  // time slices would otherwise count as ours.
  std::vector<double> runs;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = thread_cpu_ns();
    for (long t = 0; t < ticks; ++t) {
      dev->feed(*board);
      runtime->tick();
      ++dev->tick;
    }
    runs.push_back((thread_cpu_ns() - t0) / static_cast<double>(ticks));
  }
  std::sort(runs.begin(), runs.end());
  const auto& s = runtime->controller().state();
  std::printf("%-26s %10.1f %10.1f  state=%s faults=0x%x tx=%.1f B/tick\n", c.name, runs[runs.size() / 2], runs.front(),
              vf::runtime::run_state_name(s.run_state), s.faults,
              static_cast<double>(board->host_link.tx_bytes()) / static_cast<double>(ticks * repeats));
  return runs[runs.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vfbench_runtime: host ns per full runtime tick"};
  long ticks = 300000;
  int repeats = 5;
  app.add_option("--ticks", ticks, "Ticks per run")->check(CLI::PositiveNumber);
  app.add_option("--repeats", repeats, "Runs per case (the median is reported)")->check(CLI::PositiveNumber);
  VF_CLI_PARSE(app, argc, argv)
  const Case cases[] = {
      {"tick none (isotropic)", vf::FixtureKind::None, 64, vf::runtime::VisionMode::Off},
      {"tick target", vf::FixtureKind::Target, 64, vf::runtime::VisionMode::Off},
      {"tick curve 64", vf::FixtureKind::Curve, 64, vf::runtime::VisionMode::Off},
      {"tick curve 1024", vf::FixtureKind::Curve, 1024, vf::runtime::VisionMode::Off},
      {"tick curve 4096", vf::FixtureKind::Curve, 4096, vf::runtime::VisionMode::Off},
      {"tick tube 1024", vf::FixtureKind::Tube, 1024, vf::runtime::VisionMode::Off},
      {"tick paper vision 30 Hz", vf::FixtureKind::Curve, 64, vf::runtime::VisionMode::Paper},
  };
  std::printf("%-26s %10s %10s   (thread CPU ns per tick)\n", "case", "median", "min");
  for (const Case& c : cases) (void)run_case(c, ticks, repeats);
  return 0;
}
