// On-target benchmark (vf-bench.elf, a firmware-class image: the heap trap is
// linked). Runs each fixture kind's full control tick -- sense, fixture,
// scaling, servo, PWM (vf::runtime::Controller::tick) -- and the bare eq. (6)
// against the sim board's stage (boards/sim), and prints
//   bench <case> insns_per_tick=<N> max_insns=<M> stack_bytes=<S>
// The vision cases tick the whole runtime in VisionMode::Paper,
// fed with tracker frames over the host link, once with the paper's scheme
// and once with latency compensation and curvature feed-forward.
// Run it under `qemu-system-arm -M mps2-an386 -icount shift=0`: one
// instruction per virtual nanosecond, so SysTick (25 MHz) counts one per 40
// instructions. Each tick is timed on its own and the counts are summed over
// many ticks, which averages the 40-instruction quantum out; the calibration
// case checks the conversion against a loop of known length.
#include "board.hpp"

#include "vf/board/sim/memory_drivers.hpp"
#include "vf/board/sim/stage.hpp"

#include "vf/cortex_m/registers.hpp"
#include "vf/cortex_m/semihosting.hpp"
#include "vf/cortex_m/startup.hpp"
#include "vf/runtime/controller.hpp"
#include "vf/link/runtime.hpp"

#include "support/tube_then_cone.hpp"

#include <cmath>
#include <cstring>
#include <new>

namespace {

using vf::Real;
using vf::Vec3;
using vf::cortex_m::reg32;

constexpr std::uint32_t kInsnsPerSysTick = 1'000'000'000U / vf::board::kCoreClockHz;  // 40
constexpr std::uint32_t kWarmupTicks = 300;   // tare (100) and the tracker's first search
constexpr std::uint32_t kMeasuredTicks = 2000;
constexpr Real kRateHz = 1000;

// --- instruction meter on a free-running SysTick ---------------------------
void start_meter() { vf::cortex_m::start_systick(vf::cortex_m::kSysTickMaxReload + 1U, false); }
inline std::uint32_t meter_now() { return reg32(vf::cortex_m::kSysTickVal); }
// SysTick counts down and wraps at 2^24.
inline std::uint32_t meter_elapsed(std::uint32_t start, std::uint32_t end) {
  return (start - end) & vf::cortex_m::kSysTickMaxReload;
}


// Cost of an empty timed region (two reads), in SysTick counts x kMeasuredTicks.
std::uint32_t g_empty_counts = 0;

struct Tally {
  std::uint64_t counts = 0;
  std::uint32_t max_counts = 0;
  std::uint32_t ticks = 0;
  void add(std::uint32_t c) {
    counts += c;
    if (c > max_counts) max_counts = c;
    ++ticks;
  }
  // Mean instructions per tick, less the meter's own cost (measured over
  // kMeasuredTicks; a tally of fewer ticks takes its share).
  std::uint32_t mean_insns() const {
    if (ticks == 0) return 0;
    const std::uint64_t empty = std::uint64_t{g_empty_counts} * ticks / kMeasuredTicks;
    const std::uint64_t net = counts > empty ? counts - empty : 0;
    return static_cast<std::uint32_t>(net * kInsnsPerSysTick / ticks);
  }
};

// The last controller or runtime case, for the ratio and difference lines.
Tally g_last_tally;
Tally g_last_frame_ticks;  // of the last runtime case with a tracker feed

void print_case(const char* name, const Tally& t, std::size_t stack_bytes) {
  vf::semihost::write("bench ");
  vf::semihost::write(name);
  vf::semihost::write(" insns_per_tick=");
  vf::semihost::write_unsigned(t.mean_insns());
  vf::semihost::write(" max_insns=");
  vf::semihost::write_unsigned(t.max_counts * kInsnsPerSysTick);
  vf::semihost::write(" tick_stack_bytes=");
  vf::semihost::write_unsigned(stack_bytes);
  vf::semihost::write("\n");
}

// The bounded worst case: the worst tick at most 1.5x the mean and at most
// kWorstTickBound instructions. Cases whose cost is the closest-point
// tracker's, and the runtime ticks fed with tracker frames, fail the
// benchmark when out of bounds; the others are reported.
constexpr std::uint32_t kWorstTickBound = 8000;
std::uint32_t g_bounded_cases = 0;
std::uint32_t g_unbounded_cases = 0;
bool g_bounds_ok = true;

// `part` names one population of a case's ticks ("" for all of them).
void check_bounds(const char* name, const Tally& t, bool enforced, const char* part = "") {
  const std::uint32_t worst = t.max_counts * kInsnsPerSysTick;
  const std::uint32_t mean = t.mean_insns();
  const bool within = mean > 0 && 2 * worst <= 3 * mean && worst <= kWorstTickBound;
  (within ? g_bounded_cases : g_unbounded_cases) += 1;
  if (!within && enforced) g_bounds_ok = false;
  vf::semihost::write("bench ");
  vf::semihost::write(name);
  vf::semihost::write(part);
  vf::semihost::write(" worst_over_mean_x1000=");
  vf::semihost::write_unsigned(mean == 0 ? 0 : 1000UL * worst / mean);
  vf::semihost::write(within ? " within_bounds" : (enforced ? " OUT_OF_BOUNDS" : " out_of_bounds (reported)"));
  vf::semihost::write("\n");
}

// The mean goals of a tick (docs/benchmarks.md): a tick that runs the fixture
// at most kFixtureTickGoal instructions, the two-rate pipeline's servo-only
// tick at most kServoOnlyTickGoal. A case given a goal fails the benchmark
// when its mean is over it.
constexpr std::uint32_t kFixtureTickGoal = 3000;
constexpr std::uint32_t kServoOnlyTickGoal = 1200;
std::uint32_t g_goals_met = 0;
bool g_goals_ok = true;

void check_mean_goal(const char* name, const Tally& t, std::uint32_t goal, const char* part = "") {
  const std::uint32_t mean = t.mean_insns();
  const bool within = mean > 0 && mean <= goal;
  if (within) ++g_goals_met;
  if (!within) g_goals_ok = false;
  vf::semihost::write("bench ");
  vf::semihost::write(name);
  vf::semihost::write(part);
  vf::semihost::write(" mean_goal_insns=");
  vf::semihost::write_unsigned(goal);
  vf::semihost::write(within ? " within_goal\n" : " OVER_GOAL\n");
}

void write_signed(std::int64_t n) {
  vf::semihost::write(n < 0 ? "-" : "+");
  vf::semihost::write_unsigned(static_cast<unsigned long>(n < 0 ? -n : n));
}

// A loop of exactly 2 instructions per iteration (subs + bne) validates the
// 40-instructions-per-count conversion.
void calibrate() {
  constexpr std::uint32_t kIterations = 100'000;
  const std::uint32_t start = meter_now();
  std::uint32_t n = kIterations;
  __asm__ volatile(
      "1: subs %0, %0, #1\n\t"
      "bne 1b"
      : "+r"(n)
      :
      : "cc");
  const std::uint32_t end = meter_now();
  vf::semihost::write("bench calibration loop_insns=");
  vf::semihost::write_unsigned(2 * kIterations);
  vf::semihost::write(" measured_insns=");
  vf::semihost::write_unsigned(meter_elapsed(start, end) * kInsnsPerSysTick);
  vf::semihost::write("\n");

  std::uint64_t empty = 0;
  for (std::uint32_t i = 0; i < kMeasuredTicks; ++i) {
    const std::uint32_t a = meter_now();
    const std::uint32_t b = meter_now();
    empty += meter_elapsed(a, b);
  }
  g_empty_counts = static_cast<std::uint32_t>(empty);
}

// --- devices the runtime wants besides the stage: the sim board's ----------
// (static: the memory serial port's buffer does not belong on the stack).
vf::board::sim::MemorySerialPort g_null_serial;

// --- the paths ---------------------------------------------------------------
constexpr Real kPathLength_m = 0.1F;
constexpr Real kSineAmplitude_m = 0.01F;
constexpr Real kSinePeriod_m = 0.05F;
constexpr Real kTwoPi = 6.2831853F;

// The sine path's point at x, and its (not unit) tangent there. Computed at
// set-up or between timed ticks, never inside one.
Vec3 sine_point(Real x_m) { return Vec3(x_m, kSineAmplitude_m * std::sin(kTwoPi * x_m / kSinePeriod_m), 0); }
Vec3 sine_tangent(Real x_m) {
  return Vec3(1, kSineAmplitude_m * kTwoPi / kSinePeriod_m * std::cos(kTwoPi * x_m / kSinePeriod_m), 0);
}

// `vertices` vertices spaced `spacing_m` apart in x (the default spreads them
// over kPathLength_m).
template <std::size_t N>
void fill_sine_path(vf::PathBuffer<N>& path, std::size_t vertices, Real spacing_m = 0) {
  path.clear();
  const Real dx = spacing_m > 0 ? spacing_m : kPathLength_m / static_cast<Real>(vertices - 1);
  for (std::size_t i = 0; i < vertices; ++i) {
    (void)path.append(sine_point(dx * static_cast<Real>(i)));
  }
}

// A tracker like host_sim's camera: a frame every 1/30 s, reaching
// the host link 60 ms (two frames) after capture, in the base frame, formed
// the way the world's RuntimeController::send_measurement forms it: the path
// point's offset from the tool, measured at capture, plus the tool position
// when the frame is sent (so the runtime's point_uses_position_at_receipt
// correction runs). The sine's point at the tool's x stands in for the
// closest point, and there is no camera noise: the controller's work per
// frame does not depend on either. Frames are encoded between ticks; the
// runtime's tick decodes and handles them, as it would on the board.
class TrackerFeed final : public vf::hal::SerialPort {
 public:
  static constexpr std::uint64_t kLatencyUs = 60000;
  static constexpr std::uint64_t kFramesPerSecond = 30;

  // Between ticks: captures a frame when one is due, and queues every frame
  // whose latency has passed. True when a frame arrives at this tick.
  bool before_tick(std::uint64_t now_us, const Vec3& tool_m) {
    const std::uint32_t sent_before = sent_;
    if (rx_read_ == rx_size_) rx_read_ = rx_size_ = 0;
    if (now_us >= capture_time_us(captured_) && in_flight_count_ < kInFlight) {
      Capture& c = in_flight_[(in_flight_first_ + in_flight_count_) % kInFlight];
      c.time_us = capture_time_us(captured_);
      c.offset_m = sine_point(tool_m.x()) - tool_m;
      c.tangent = sine_tangent(tool_m.x()).normalized();
      ++in_flight_count_;
      ++captured_;
    }
    while (in_flight_count_ > 0 && now_us >= in_flight_[in_flight_first_].time_us + kLatencyUs) {
      const Capture& c = in_flight_[in_flight_first_];
      vf::protocol::TrackerMeasurement m;
      m.sequence = sent_;
      m.capture_time_us = c.time_us;
      m.frame = static_cast<std::uint8_t>(vf::protocol::MeasurementFrame::Base);
      const Vec3 point = tool_m + c.offset_m;
      for (int i = 0; i < 3; ++i) {
        m.point[i] = point[i];
        m.tangent[i] = c.tangent[i];
      }
      const std::size_t n = encoder_.encode(m, rx_ + rx_size_, sizeof rx_ - rx_size_);
      if (n == 0) break;  // the link has not read the last ones: keep this one
      rx_size_ += n;
      ++sent_;
      in_flight_first_ = (in_flight_first_ + 1) % kInFlight;
      --in_flight_count_;
    }
    return sent_ != sent_before;
  }
  std::uint32_t sent() const { return sent_; }

  // A driver handing over what its receive buffer holds: one copy.
  std::size_t read(std::uint8_t* data, std::size_t capacity) override {
    const std::size_t pending = rx_size_ - rx_read_;
    const std::size_t n = pending < capacity ? pending : capacity;
    if (n > 0) std::memcpy(data, rx_ + rx_read_, n);
    rx_read_ += n;
    return n;
  }
  std::size_t write(const std::uint8_t*, std::size_t size) override { return size; }
  bool take_overrun() override { return false; }

 private:
  struct Capture {
    std::uint64_t time_us = 0;
    Vec3 offset_m = Vec3::Zero();
    Vec3 tangent = Vec3::Zero();
  };
  // Frame k is captured at k / 30 s (whole microseconds).
  static std::uint64_t capture_time_us(std::uint32_t k) { return k * 1'000'000ULL / kFramesPerSecond; }
  // More than the frames in flight (latency / frame interval = 1.8).
  static constexpr std::size_t kInFlight = 4;
  Capture in_flight_[kInFlight];
  std::size_t in_flight_first_ = 0;
  std::size_t in_flight_count_ = 0;
  std::uint32_t captured_ = 0;
  std::uint32_t sent_ = 0;
  vf::protocol::MessageEncoder encoder_;
  std::uint8_t rx_[2 * vf::protocol::kMaxWireFrame] = {};
  std::size_t rx_size_ = 0;
  std::size_t rx_read_ = 0;
};

vf::PathBuffer<64> g_path_64;
vf::ClosestPointTrackerBuffer<64> g_tracker_64;
vf::PathBuffer<1024> g_path_1024;
vf::ClosestPointTrackerBuffer<1024> g_tracker_1024;
vf::PathBuffer<4096> g_path_4096;
vf::ClosestPointTrackerBuffer<4096> g_tracker_4096;

alignas(vf::runtime::Controller) unsigned char g_controller_storage[sizeof(vf::runtime::Controller)];
alignas(vf::runtime::Runtime) unsigned char g_runtime_storage[sizeof(vf::runtime::Runtime)];

vf::runtime::ControllerConfig controller_config(const vf::FixtureConfig& fixture) {
  vf::runtime::ControllerConfig c;
  c.rate_hz = kRateHz;
  c.fixture = fixture;
  return c;
}

// The hand: off the handle while the controller tares, then pushing forward
// along x with a sideways component, as in the paper's path-following task.
const Vec3 kHandForce_n(2.0F, 0.4F, 0.1F);
constexpr double kPeriod_s = 1.0 / static_cast<double>(kRateHz);

void set_hand(vf::board::sim::SimStage& stage, bool on) {
  stage.set_hand_force_n(on ? static_cast<double>(kHandForce_n.x()) : 0.0,
                         on ? static_cast<double>(kHandForce_n.y()) : 0.0,
                         on ? static_cast<double>(kHandForce_n.z()) : 0.0);
}

Vec3 position_of(const vf::board::sim::SimStage& stage) {
  return Vec3(static_cast<Real>(stage.position_m(0)), static_cast<Real>(stage.position_m(1)),
              static_cast<Real>(stage.position_m(2)));
}

bool fail(const char* name, const char* what, std::uint32_t faults = 0, const char* detail = nullptr) {
  vf::semihost::write("bench ");
  vf::semihost::write(name);
  vf::semihost::write(" FAILED: ");
  vf::semihost::write(what);
  if (detail != nullptr) {
    vf::semihost::write(" ");
    vf::semihost::write(detail);
  }
  for (std::size_t bit = 0; bit < 32; ++bit) {
    if ((faults & (1UL << bit)) == 0) continue;
    vf::semihost::write(" [");
    vf::semihost::write(vf::runtime::fault_name(bit));
    vf::semihost::write("]");
  }
  vf::semihost::write("\n");
  return false;
}

// Full controller tick for one fixture configuration. With a fixture rate
// divisor above 1 (two rates), the servo-only ticks and the ticks that also
// run the reference and fixture stages are reported apart as well.
// The last case's mean over the 64-vertex tube's (x 1000), printed, and
// false when over limit_x1000.
bool check_path_ratio(const char* name, std::uint32_t tube_64_mean, std::uint32_t limit_x1000) {
  const std::uint32_t ratio =
      tube_64_mean == 0 ? 0 : static_cast<std::uint32_t>(1000UL * g_last_tally.mean_insns() / tube_64_mean);
  vf::semihost::write("bench ");
  vf::semihost::write(name);
  vf::semihost::write(" ratio_x1000=");
  vf::semihost::write_unsigned(ratio);
  vf::semihost::write(" limit_x1000=");
  vf::semihost::write_unsigned(limit_x1000);
  vf::semihost::write("\n");
  if (tube_64_mean == 0 || ratio > limit_x1000) return fail(name, "the mean is over its limit against the 64-vertex tube's");
  return true;
}

__attribute__((noinline)) bool run_controller_case(const char* name, vf::Path& path, vf::ClosestPointTracker& tracker,
                         const vf::FixtureConfig& fixture, std::uint16_t fixture_rate_divisor = 1,
                         bool bounds_enforced = false, bool goals_enforced = false) {
  vf::board::sim::SimStage plant;
  auto* controller = new (g_controller_storage) vf::runtime::Controller(path, tracker);
  bool ok = true;
  vf::runtime::ControllerConfig config = controller_config(fixture);
  config.fixture_rate_divisor = fixture_rate_divisor;
  const vf::ConfigError e = controller->configure(config);
  if (!e.ok()) ok = fail(name, e.field, 0, e.problem);
  if (ok) (void)controller->command(vf::runtime::RunCommand::Start);
  Tally tally;
  Tally servo_only;
  Tally fixture_ticks;
  Tally switch_ticks;  // the ticks at which a task moves to its next segment
  std::uint32_t first_switch_tick = 0;  // counted from the first measured tick
  // A task that switches by progress: the measured ticks before its first
  // switch at which the tool is inside S(mu) within mu of the target's arc
  // length (the ticks on which the switch waits for the path check).
  const vf::Advance& progress = fixture.task.segments[0].advance;
  const bool by_progress = fixture.kind == vf::FixtureKind::Task && progress.kind == vf::AdvanceKind::SphereOnPath;
  std::uint32_t dwell_ticks = 0;
  std::uint64_t now_us = 0;
  const std::size_t stack_base = vf::cortex_m::repaint_stack();
  for (std::uint32_t t = 0; ok && t < kWarmupTicks + kMeasuredTicks; ++t) {
    set_hand(plant, t >= kWarmupTicks / 2);
    const std::uint8_t segment_before = controller->state().fixture.task_segment;
    const std::uint32_t start = meter_now();
    controller->tick(plant.encoders, plant.force, plant.motors, now_us);
    const std::uint32_t end = meter_now();
    if (t >= kWarmupTicks) {
      tally.add(meter_elapsed(start, end));
      (controller->state().fixture_ran ? fixture_ticks : servo_only).add(meter_elapsed(start, end));
      if (controller->state().fixture.task_segment != segment_before) {
        if (switch_ticks.ticks == 0) first_switch_tick = t - kWarmupTicks;
        switch_ticks.add(meter_elapsed(start, end));
      }
      const vf::FixtureOutput& out = controller->state().fixture;
      if (by_progress && out.task_segment == 0 && std::fabs(out.s_hat_m - progress.s_m) <= progress.radius_m &&
          (position_of(plant) - progress.center).norm() <= progress.radius_m) {
        ++dwell_ticks;
      }
    }
    plant.advance(kPeriod_s);
    now_us += 1000;
  }
  const std::size_t stack = vf::cortex_m::stack_high_water_bytes() - stack_base;
  if (ok && controller->state().run_state != vf::runtime::RunState::Running) {
    ok = fail(name, "the controller is not running (fault or still taring)", controller->state().faults);
  }
  if (ok && plant.position_m(0) <= 0.001) ok = fail(name, "the tool did not move along the path");
  if (ok && fixture.kind == vf::FixtureKind::Task && controller->state().fixture.task_segment < 1) {
    ok = fail(name, "the task never switched to its second segment");
  }
  if (ok) print_case(name, tally, stack);
  // With two rates the all-ticks ratio mixes the two populations (reported;
  // each is bounded on its own below).
  if (ok) check_bounds(name, tally, bounds_enforced && fixture_rate_divisor == 1);
  if (ok && switch_ticks.ticks > 0) {
    vf::semihost::write("bench ");
    vf::semihost::write(name);
    vf::semihost::write(" switch_ticks=");
    vf::semihost::write_unsigned(switch_ticks.ticks);
    vf::semihost::write(" switch_tick_max_insns=");
    vf::semihost::write_unsigned(switch_ticks.max_counts * kInsnsPerSysTick);
    vf::semihost::write(" first_switch_at_tick=");
    vf::semihost::write_unsigned(first_switch_tick);
    if (by_progress) {
      vf::semihost::write(" dwell_ticks_before_switch=");
      vf::semihost::write_unsigned(dwell_ticks);
    }
    // The switch tick against the case's mean: within 1.5x it and 8,000.
    const std::uint32_t worst = switch_ticks.max_counts * kInsnsPerSysTick;
    const bool within = 2 * worst <= 3 * tally.mean_insns() && worst <= kWorstTickBound;
    if (!within && bounds_enforced) g_bounds_ok = false;
    vf::semihost::write(within ? " switch_within_bounds\n"
                               : (bounds_enforced ? " switch_OUT_OF_BOUNDS\n" : " switch_out_of_bounds (reported)\n"));
  }
  if (ok && fixture_rate_divisor > 1) {
    vf::semihost::write("bench ");
    vf::semihost::write(name);
    vf::semihost::write(" servo_only_insns_per_tick=");
    vf::semihost::write_unsigned(servo_only.mean_insns());
    vf::semihost::write(" servo_only_max_insns=");
    vf::semihost::write_unsigned(servo_only.max_counts * kInsnsPerSysTick);
    vf::semihost::write(" fixture_tick_insns_per_tick=");
    vf::semihost::write_unsigned(fixture_ticks.mean_insns());
    vf::semihost::write(" fixture_tick_max_insns=");
    vf::semihost::write_unsigned(fixture_ticks.max_counts * kInsnsPerSysTick);
    vf::semihost::write("\n");
    // Two populations by design: a servo-only tick and a tick that also runs
    // the fixture stage. The all-ticks ratio above mixes them (reported);
    // each is bounded on its own.
    check_bounds(name, servo_only, bounds_enforced, "_servo_only");
    check_bounds(name, fixture_ticks, bounds_enforced, "_fixture_ticks");
  }
  if (ok && goals_enforced) {
    check_mean_goal(name, fixture_ticks, kFixtureTickGoal, fixture_rate_divisor > 1 ? "_fixture_ticks" : "");
    if (fixture_rate_divisor > 1) check_mean_goal(name, servo_only, kServoOnlyTickGoal, "_servo_only");
  }
  g_last_tally = tally;
  controller->~Controller();
  return ok;
}

// The link's share of the runtime tick, timed part by part: what
// Runtime::tick does around Controller::tick (link in, the link check,
// telemetry out, the watchdog), in the same order.
struct LinkParts {
  Tally poll;        // HostLink::poll: read, decode, handle requests and tracker frames
  Tally controller;  // Controller::check_link and Controller::tick
  Tally publish;     // HostLink::publish: fault reports, telemetry, the port write
  Tally frame_poll;  // poll on the ticks at which a tracker frame arrives
};

void split_tick(vf::runtime::Runtime& runtime, const vf::hal::Devices& devices, LinkParts& parts, bool frame) {
  const std::uint32_t t0 = meter_now();
  const std::uint64_t now_us = devices.clock.now_us();
  runtime.link().poll(devices.host_link, now_us);
  const std::uint32_t t1 = meter_now();
  const vf::protocol::DecoderCounters& link = runtime.link().decoder_counters();
  runtime.controller().check_link(link.dropped(), link.frames_ok, now_us);
  runtime.controller().tick(devices.encoders, devices.force, devices.motors, now_us);
  const std::uint32_t t2 = meter_now();
  runtime.link().publish(devices.host_link);
  devices.watchdog.kick();
  const std::uint32_t t3 = meter_now();
  parts.poll.add(meter_elapsed(t0, t1));
  parts.controller.add(meter_elapsed(t1, t2));
  parts.publish.add(meter_elapsed(t2, t3));
  if (frame) parts.frame_poll.add(meter_elapsed(t0, t1));
}

void print_link_parts(const char* name, const LinkParts& parts) {
  const char* labels[] = {"part_link_poll_", "part_link_controller_", "part_link_publish_", "part_link_frame_poll_"};
  const Tally* tallies[] = {&parts.poll, &parts.controller, &parts.publish, &parts.frame_poll};
  for (std::size_t i = 0; i < 4; ++i) {
    if (tallies[i]->ticks == 0) continue;
    vf::semihost::write("bench ");
    vf::semihost::write(labels[i]);
    vf::semihost::write(name);
    vf::semihost::write(" insns_per_tick=");
    vf::semihost::write_unsigned(tallies[i]->mean_insns());
    vf::semihost::write(" max_insns=");
    vf::semihost::write_unsigned(tallies[i]->max_counts * kInsnsPerSysTick);
    vf::semihost::write("\n");
  }
}

// The whole runtime tick: host link in, controller, telemetry out, watchdog.
// With a tracker feed, its frames arrive on the host link: the tick a frame
// completes on decodes it, the next hands the measurement to the controller
// (both reported apart). With `split`, the link's parts are timed apart
// instead (print_link_parts) and the case's own lines are not printed.
__attribute__((noinline)) bool run_runtime_case(const char* name, vf::Path& path, vf::ClosestPointTracker& tracker,
                      const vf::runtime::ControllerConfig& config, TrackerFeed* tracker_feed = nullptr,
                      bool split = false, bool bounds_enforced = false) {
  vf::board::sim::SimStage plant;
  vf::hal::SerialPort& serial = tracker_feed != nullptr ? static_cast<vf::hal::SerialPort&>(*tracker_feed) : g_null_serial;
  vf::board::sim::SimClock clock;
  vf::board::sim::SimWatchdog watchdog;
  const vf::hal::Devices devices{plant.encoders, plant.force, plant.motors, serial, clock, watchdog};
  auto* runtime = new (g_runtime_storage) vf::runtime::Runtime(devices, path, tracker);
  bool ok = true;
  const vf::ConfigError e = runtime->configure(config);
  if (!e.ok()) ok = fail(name, e.field, 0, e.problem);
  if (ok) (void)runtime->controller().command(vf::runtime::RunCommand::Start);
  Tally tally;
  Tally frame_ticks;     // the ticks at which a tracker frame arrives
  Tally handover_ticks;  // the ticks after those: the measurement reaches the controller
  bool frame_before = false;
  LinkParts parts;
  const std::size_t stack_base = vf::cortex_m::repaint_stack();
  for (std::uint32_t t = 0; ok && t < kWarmupTicks + kMeasuredTicks; ++t) {
    set_hand(plant, t >= kWarmupTicks / 2);
    const bool frame = tracker_feed != nullptr && tracker_feed->before_tick(clock.now_us(), position_of(plant));
    if (split) {
      if (t >= kWarmupTicks) {
        split_tick(*runtime, devices, parts, frame);
      } else {
        runtime->tick();
      }
      plant.advance(kPeriod_s);
      clock.advance_us(1000);
      continue;
    }
    const std::uint32_t start = meter_now();
    runtime->tick();
    const std::uint32_t end = meter_now();
    if (t >= kWarmupTicks) tally.add(meter_elapsed(start, end));
    if (t >= kWarmupTicks && frame) frame_ticks.add(meter_elapsed(start, end));
    if (t >= kWarmupTicks && frame_before) handover_ticks.add(meter_elapsed(start, end));
    frame_before = frame;
    plant.advance(kPeriod_s);
    clock.advance_us(1000);
  }
  const std::size_t stack = vf::cortex_m::stack_high_water_bytes() - stack_base;
  const vf::runtime::StateRecord& s = runtime->controller().state();
  if (ok && s.run_state != vf::runtime::RunState::Running) ok = fail(name, "the runtime is not running", s.faults);
  if (ok && plant.position_m(0) <= 0.001) ok = fail(name, "the tool did not move along the path");
  // Every frame reached the controller and was taken (a refused one is
  // answered with a Nack), and the last is current.
  if (ok && tracker_feed != nullptr) {
    if (runtime->link().counters().nacks_sent != 0) ok = fail(name, "a tracker frame was refused");
    if (ok && (s.reference.vision_stale || s.reference.vision.sequence + 1 != tracker_feed->sent())) {
      ok = fail(name, "the controller does not hold the newest tracker frame");
    }
  }
  if (split) {
    if (ok) print_link_parts(name, parts);
    runtime->~Runtime();
    return ok;
  }
  if (ok) print_case(name, tally, stack);
  if (ok) check_bounds(name, tally, bounds_enforced);
  if (ok && tracker_feed != nullptr) {
    vf::semihost::write("bench ");
    vf::semihost::write(name);
    vf::semihost::write(" frame_ticks=");
    vf::semihost::write_unsigned(frame_ticks.ticks);
    vf::semihost::write(" insns_per_frame_tick=");
    vf::semihost::write_unsigned(frame_ticks.mean_insns());
    vf::semihost::write(" frame_tick_max_insns=");
    vf::semihost::write_unsigned(frame_ticks.max_counts * kInsnsPerSysTick);
    vf::semihost::write(" insns_per_handover_tick=");
    vf::semihost::write_unsigned(handover_ticks.mean_insns());
    vf::semihost::write(" handover_tick_max_insns=");
    vf::semihost::write_unsigned(handover_ticks.max_counts * kInsnsPerSysTick);
    vf::semihost::write("\n");
  }
  g_last_tally = tally;
  g_last_frame_ticks = frame_ticks;
  runtime->~Runtime();
  return ok;
}

// The bare eq. (6) for n = 1: v = c (D + c_tau (I - D)) f without forming D.
__attribute__((noinline)) bool run_eq6_case() {
  vf::Admittance a{0.005F, 0.3F};
  volatile Real sink = 0;
  Vec3 u = vf::unit_or_zero(Vec3(1, 2, 3));
  Vec3 f(1.0F, -2.0F, 0.5F);
  Tally tally;
  const std::size_t stack_base = vf::cortex_m::repaint_stack();
  for (std::uint32_t t = 0; t < kMeasuredTicks; ++t) {
    f.x() += 1e-4F;  // fresh inputs each call, so nothing is hoisted
    const std::uint32_t start = meter_now();
    const Vec3 v = vf::admittance_velocity_unit(a, u, f);
    sink = v.x() + v.y() + v.z();
    const std::uint32_t end = meter_now();
    tally.add(meter_elapsed(start, end));
  }
  (void)sink;
  print_case("eq6_bare", tally, vf::cortex_m::stack_high_water_bytes() - stack_base);
  return true;
}

// Parts of the tick on their own, to show what dominates it.
template <typename Body>
__attribute__((noinline)) Tally run_part(const char* name, Body body) {
  Tally tally;
  const std::size_t stack_base = vf::cortex_m::repaint_stack();
  for (std::uint32_t t = 0; t < kMeasuredTicks; ++t) {
    const std::uint32_t start = meter_now();
    body(t);
    const std::uint32_t end = meter_now();
    tally.add(meter_elapsed(start, end));
  }
  print_case(name, tally, vf::cortex_m::stack_high_water_bytes() - stack_base);
  return tally;
}

// A 20 mm jump of the tool, every 250 ticks, beside the dense path (4,096
// vertices over 0.1 m), timed as whole Controller ticks of a hard tube: the
// x encoder reads 20 mm more (20,000 counts of the sim stage) for 250 ticks,
// then true again. The tracker re-acquires over ticks of bounded work, the
// tube holding still meanwhile. The supervisor would latch such a jump, and
// the following error it makes, as faults; here the jump is the tracker's
// test, so those two margins take it.
__attribute__((noinline)) bool run_jump_case(const vf::FixtureConfig& tube) {
  constexpr const char* kName = "jump_20mm_tube_4096_dense";
  constexpr std::uint32_t kJumpEvery = 250;
  constexpr std::uint32_t kJumpCounts = 20000;
  vf::board::sim::SimStage plant;
  auto* controller = new (g_controller_storage) vf::runtime::Controller(g_path_4096, g_tracker_4096);
  vf::runtime::ControllerConfig config = controller_config(tube);
  config.safety.encoder_jump_margin_m = 0.03F;
  config.safety.following_error_limit_m = 0.03F;
  bool ok = true;
  const vf::ConfigError e = controller->configure(config);
  if (!e.ok()) ok = fail(kName, e.field, 0, e.problem);
  if (ok) (void)controller->command(vf::runtime::RunCommand::Start);
  Tally tally;
  vf::TrackerStats before;
  std::uint32_t holding = 0;
  std::uint32_t longest_hold = 0;
  std::uint64_t now_us = 0;
  const std::size_t stack_base = vf::cortex_m::repaint_stack();
  for (std::uint32_t t = 0; ok && t < kWarmupTicks + kMeasuredTicks; ++t) {
    set_hand(plant, t >= kWarmupTicks / 2);
    if (t == kWarmupTicks) before = g_tracker_4096.stats();
    if (t >= kWarmupTicks && ((t - kWarmupTicks) / kJumpEvery) % 2 == 1) {
      std::uint32_t counts[vf::hal::kAxisCount];
      (void)plant.encoders.read(counts);
      plant.encoders.set_count(0, counts[0] + kJumpCounts);
    }
    const std::uint32_t start = meter_now();
    controller->tick(plant.encoders, plant.force, plant.motors, now_us);
    const std::uint32_t end = meter_now();
    if (t >= kWarmupTicks) {
      tally.add(meter_elapsed(start, end));
      holding = controller->state().fixture.mode == vf::Mode::Degenerate ? holding + 1 : 0;
      if (holding > longest_hold) longest_hold = holding;
    }
    plant.advance(kPeriod_s);
    now_us += 1000;
  }
  const std::size_t stack = vf::cortex_m::stack_high_water_bytes() - stack_base;
  if (ok && controller->state().run_state != vf::runtime::RunState::Running) {
    ok = fail(kName, "the controller is not running (fault or still taring)", controller->state().faults);
  }
  const vf::TrackerStats& after = g_tracker_4096.stats();
  if (ok && after.acquisitions - before.acquisitions < kMeasuredTicks / kJumpEvery - 1) {
    ok = fail(kName, "the tracker did not see every jump");
  }
  if (ok) {
    print_case(kName, tally, stack);
    vf::semihost::write("bench jump_20mm_tube_4096_dense jumps=");
    vf::semihost::write_unsigned(after.acquisitions - before.acquisitions);
    vf::semihost::write(" acquiring_ticks=");
    vf::semihost::write_unsigned(after.acquiring_ticks - before.acquiring_ticks);
    vf::semihost::write(" longest_hold_ticks=");
    vf::semihost::write_unsigned(longest_hold);
    vf::semihost::write(" bound_ticks=");
    vf::semihost::write_unsigned(vf::reacquire_tick_bound(4096));
    vf::semihost::write("\n");
    // Hold ticks skip the tube's math, which lowers the mean; a re-acquiring
    // tick checks fewer capsules than a tracking one, so that the worst tick
    // stays within 1.5x the mean all the same.
    check_bounds(kName, tally, true);
  }
  if (ok && tally.max_counts * kInsnsPerSysTick > kWorstTickBound) ok = fail(kName, "a tick took more than 8,000 instructions");
  if (ok && longest_hold > vf::reacquire_tick_bound(4096)) ok = fail(kName, "re-acquisition took longer than its bound");
  controller->~Controller();
  return ok;
}

// The tool's path for the fixture-only parts: 10 um per tick along x, 0.2 mm
// beside the sine path.
Vec3 tool_at(std::uint32_t t) {
  const Real x = 1e-5F * static_cast<Real>(t);
  return Vec3(x, 0.0002F + 0.01F * std::sin(6.2831853F * x / 0.05F), 0);
}

__attribute__((noinline)) void run_parts(const vf::FixtureConfig& curve, const vf::FixtureConfig& tube) {
  // Sensing: 3 encoders unwrapped, 6 force channels tared, C (6 x 8), R, filters.
  vf::runtime::Sensing sensing;
  vf::runtime::SensingConfig sensing_config;
  sensing_config.tare_samples = 1;
  (void)sensing.configure(sensing_config, 1.0F / kRateHz);
  sensing.start_tare();
  std::uint32_t counts[vf::hal::kAxisCount] = {0, 0, 0};
  std::int32_t codes[vf::hal::kMaxForceChannels] = {1, 2, 3, 4, 5, 6, 0, 0};
  (void)sensing.update(counts, 32, 0, codes, 0);
  volatile Real sink = 0;
  run_part("part_sensing", [&](std::uint32_t t) {
    counts[0] = t;
    codes[0] = static_cast<std::int32_t>(t);
    sink = sensing.update(counts, 32, 0, codes, 0).f_n.x();
  });
  // The sim board's memory drivers' HAL calls (in place of hardware drivers).
  vf::board::sim::SimStage plant;
  set_hand(plant, true);
  run_part("part_plant_io", [&](std::uint32_t) {
    std::uint32_t c[vf::hal::kAxisCount];
    std::int32_t k[vf::hal::kMaxForceChannels];
    vf::hal::Encoders& encoders = plant.encoders;
    vf::hal::ForceAdc& force = plant.force;
    vf::hal::MotorPwm& motors = plant.motors;
    (void)encoders.read(c);
    (void)force.read(k);
    const float duty[vf::hal::kAxisCount] = {0.1F, 0.2F, 0.3F};
    motors.write(duty);
    sink = static_cast<Real>(c[0] + static_cast<std::uint32_t>(k[0]));
  });
  // Servo, eq. (16).
  vf::runtime::JointServo servo;
  (void)servo.configure(vf::runtime::ServoConfig(), 1.0F / kRateHz);
  servo.reset(Vec3::Zero());
  run_part("part_servo", [&](std::uint32_t t) {
    sink = servo.step(Vec3(0.01F, 0.001F, 0), tool_at(t), Vec3(0.01F, 0, 0)).duty.x();
  });
  // Fixture and scaling alone, eqs. (6), (9)-(13) / (19)-(21), (31)-(32).
  vf::VirtualFixture curve_fixture(curve, &g_path_1024, &g_tracker_1024);
  (void)curve_fixture.step({tool_at(0), kHandForce_n});
  run_part("part_fixture_curve_1024", [&](std::uint32_t t) {
    sink = curve_fixture.step({tool_at(t), kHandForce_n}).v.x();
  });
  vf::VirtualFixture tube_fixture(tube, &g_path_1024, &g_tracker_1024);
  (void)tube_fixture.step({tool_at(0), kHandForce_n});
  run_part("part_fixture_tube_1024", [&](std::uint32_t t) {
    sink = tube_fixture.step({tool_at(t), kHandForce_n}).v.x();
  });
  g_tracker_1024.reset();
  (void)g_tracker_1024.update(g_path_1024, tool_at(0));
  run_part("part_closest_point_1024", [&](std::uint32_t t) {
    sink = g_tracker_1024.update(g_path_1024, tool_at(t)).s_m;
  });
  // The link's own work on one tracker frame (52 bytes on the wire): COBS
  // and CRC decoding and the payload, without the controller's handling.
  {
    vf::protocol::MessageEncoder encoder;
    vf::protocol::TrackerMeasurement m;
    m.sequence = 1234;
    m.capture_time_us = 1234567;
    m.point[0] = 0.0123F;
    m.point[1] = 0.00456F;
    m.point[2] = 0.0001F;
    m.tangent[0] = 0.99F;
    m.tangent[1] = 0.1F;
    m.tangent[2] = 0.001F;
    std::uint8_t wire[vf::protocol::kMaxWireFrame];
    const std::size_t size = encoder.encode(m, wire, sizeof wire);
    vf::protocol::FrameDecoder decoder;
    run_part("part_link_decode_tracker_frame", [&](std::uint32_t t) {
      bool done = false;
      (void)decoder.push(wire, size, done);
      vf::protocol::TrackerMeasurement out;
      if (done && vf::protocol::decode_message(decoder.frame(), out)) sink = out.point[0] + static_cast<Real>(t);
    });
  }
  // The bare eq. (6) with D formed (n = 2 style), for comparison.
  const vf::Mat3 d = vf::projector(Vec3(1, 2, 3));
  const vf::Admittance a{0.005F, 0.3F};
  run_part("eq6_with_matrix_D", [&](std::uint32_t t) {
    sink = vf::admittance_velocity(a, d, Vec3(1.0F + 1e-4F * static_cast<Real>(t), -2.0F, 0.5F)).x();
  });
  (void)sink;
}

vf::FixtureConfig base_fixture(vf::FixtureKind kind) {
  vf::FixtureConfig f;
  f.kind = kind;
  f.admittance = {0.005F, 0.1F};
  f.scaling.v_max = 0.015F;
  f.k_d = 300;
  return f;
}

}  // namespace

int main() {
  vf::board::initialize();
  start_meter();
  calibrate();
  bool ok = run_eq6_case();

  ok = run_controller_case("none", g_path_1024, g_tracker_1024, base_fixture(vf::FixtureKind::None), 1, true, true) && ok;

  vf::FixtureConfig target = base_fixture(vf::FixtureKind::Target);
  target.target = Vec3(0.05F, 0.01F, 0.005F);
  ok = run_controller_case("target", g_path_1024, g_tracker_1024, target, 1, true, true) && ok;

  vf::FixtureConfig plane = base_fixture(vf::FixtureKind::Plane);
  plane.plane.point = Vec3::Zero();
  plane.plane.normal = Vec3(0, 0, 1);
  ok = run_controller_case("plane", g_path_1024, g_tracker_1024, plane, 1, true, true) && ok;

  fill_sine_path(g_path_1024, 1024);
  ok = run_controller_case("curve_1024", g_path_1024, g_tracker_1024,
                           base_fixture(vf::FixtureKind::Curve), 1, true) && ok;

  vf::FixtureConfig tube = base_fixture(vf::FixtureKind::Tube);
  tube.admittance.c_tau = 0.0F;  // a hard tube: the paper's Table I
  // The same vertex spacing (1.59 mm, the 64-vertex path over 0.1 m), so
  // only the number of vertices changes: the paths are 0.1, 1.6 and 6.5 m.
  const Real spacing_m = kPathLength_m / 63.0F;
  fill_sine_path(g_path_64, 64);
  ok = run_controller_case("tube_64", g_path_64, g_tracker_64, tube, 1, true) && ok;
  const std::uint32_t tube_64 = g_last_tally.mean_insns();
  fill_sine_path(g_path_1024, 1024, spacing_m);
  ok = run_controller_case("tube_1024", g_path_1024, g_tracker_1024, tube, 1, true) && ok;
  // Two rates: the servo at 1 kHz, the reference and fixture stages at the
  // paper's 100 Hz.
  ok = run_controller_case("tube_1024_fixture_100hz", g_path_1024, g_tracker_1024, tube, 10, true, true) && ok;
  fill_sine_path(g_path_4096, 4096, spacing_m);
  ok = run_controller_case("tube_4096", g_path_4096, g_tracker_4096, tube, 1, true) && ok;
  // The tracker's cost must not grow with the path: at most 1.1 times the
  // 64-vertex mean (enforced).
  ok = check_path_ratio("tube_4096_over_64", tube_64, 1100) && ok;
  // The same 0.1 m path sampled 16x and 64x more densely (24 um spacing at
  // 4096): the tool crosses several segments per tick.
  fill_sine_path(g_path_1024, 1024);
  ok = run_controller_case("tube_1024_dense", g_path_1024, g_tracker_1024, tube, 1, true) && ok;
  fill_sine_path(g_path_4096, 4096);
  ok = run_controller_case("tube_4096_dense", g_path_4096, g_tracker_4096, tube, 1, true) && ok;
  // ... nor with its density: at most 1.2 times (enforced).
  ok = check_path_ratio("tube_4096_dense_over_64", tube_64, 1200) && ok;
  ok = run_jump_case(tube) && ok;

  vf::FixtureConfig cone = base_fixture(vf::FixtureKind::Cone);
  cone.cone.start = Vec3::Zero();
  cone.target = Vec3(0.1F, 0.0F, 0.0F);
  ok = run_controller_case("cone", g_path_1024, g_tracker_1024, cone, 1, true, true) && ok;

  // A task (II-C3): a hard tube that advances on the sphere S(mu) about the
  // target, then a cone built from the tube toward the target.
  vf::FixtureConfig task = base_fixture(vf::FixtureKind::Task);
  vf_test::tube_then_cone(task.task, g_path_1024.vertex(200), 0.005F);  // reached after about 1.2 s
  ok = run_controller_case("task_tube_then_cone", g_path_1024, g_tracker_1024, task, 1, true, true) && ok;
  // The same task switching by progress (sphere_on_path), with mu = 16 mm
  // about a target at x = 24 mm, past the sine's crest, on the dense path
  // (98 um apart). The chord from p(s_hat) cuts across the crest when the
  // tool enters S(mu), so the switch waits, with the tool inside S(mu), until
  // the path round the crest lies within the cone's walls; the check has
  // some 150 vertices between p(s_hat) and the target to examine.
  fill_sine_path(g_path_1024, 1024);
  const Vec3 progress_target = sine_point(0.024F);
  vf::FixtureConfig progress = base_fixture(vf::FixtureKind::Task);
  vf_test::tube_then_cone(progress.task, progress_target, 0.016F);
  progress.task.segments[0].advance.kind = vf::AdvanceKind::SphereOnPath;
  progress.task.segments[0].advance.s_m = vf::closest_point_global(g_path_1024, progress_target).s_m;
  ok = run_controller_case("task_progress_dense", g_path_1024, g_tracker_1024, progress, 1, true, true) && ok;

  ok = run_runtime_case("runtime_tube_1024", g_path_1024, g_tracker_1024, controller_config(tube)) && ok;
  ok = run_runtime_case("tube_1024", g_path_1024, g_tracker_1024, controller_config(tube), nullptr, true) && ok;

  // Vision: the curve fixture on the tracker's measured point and
  // tangent (VisionMode::Paper; the path buffer is not used), first with the
  // paper's scheme, then with the default latency compensation and
  // curvature feed-forward.
  fill_sine_path(g_path_1024, 1024);
  vf::runtime::ControllerConfig vision = controller_config(base_fixture(vf::FixtureKind::Curve));
  vision.vision_mode = vf::runtime::VisionMode::Paper;
  vision.vision_prediction.latency_compensation = false;
  vision.vision_prediction.curvature_feed_forward = false;
  TrackerFeed paper_feed;
  ok = run_runtime_case("runtime_vision_paper", g_path_1024, g_tracker_1024, vision, &paper_feed, false, true) && ok;
  const Tally paper = g_last_tally;
  const Tally paper_frame_ticks = g_last_frame_ticks;
  TrackerFeed split_feed;
  ok = run_runtime_case("vision_paper", g_path_1024, g_tracker_1024, vision, &split_feed, true) && ok;
  vision.vision_prediction = vf::runtime::VisionPrediction();
  TrackerFeed compensated_feed;
  ok = run_runtime_case("runtime_vision_compensated", g_path_1024, g_tracker_1024, vision, &compensated_feed, false,
                        true) && ok;
  TrackerFeed split_compensated_feed;
  ok = run_runtime_case("vision_compensated", g_path_1024, g_tracker_1024, vision, &split_compensated_feed, true) && ok;
  vf::semihost::write("bench runtime_vision_compensated_minus_paper insns_per_tick=");
  write_signed(static_cast<std::int64_t>(g_last_tally.mean_insns()) - static_cast<std::int64_t>(paper.mean_insns()));
  vf::semihost::write(" max_insns=");
  write_signed((static_cast<std::int64_t>(g_last_tally.max_counts) - static_cast<std::int64_t>(paper.max_counts)) *
               kInsnsPerSysTick);
  vf::semihost::write(" insns_per_frame_tick=");
  write_signed(static_cast<std::int64_t>(g_last_frame_ticks.mean_insns()) -
               static_cast<std::int64_t>(paper_frame_ticks.mean_insns()));
  vf::semihost::write("\n");

  fill_sine_path(g_path_1024, 1024);
  run_parts(base_fixture(vf::FixtureKind::Curve), tube);

  vf::semihost::write("bench stack_high_water_bytes=");
  vf::semihost::write_unsigned(vf::cortex_m::stack_high_water_bytes());
  vf::semihost::write(" of ");
  vf::semihost::write_unsigned(vf::cortex_m::stack_size_bytes());
  vf::semihost::write(" (since the last repaint, bench main's frame included)\n");
  vf::semihost::write("bench bounds within=");
  vf::semihost::write_unsigned(g_bounded_cases);
  vf::semihost::write(" out=");
  vf::semihost::write_unsigned(g_unbounded_cases);
  vf::semihost::write(g_bounds_ok ? " (every enforced case within)\n" : " (an enforced case is OUT_OF_BOUNDS)\n");
  vf::semihost::write("bench mean_goals within=");
  vf::semihost::write_unsigned(g_goals_met);
  vf::semihost::write(g_goals_ok ? " (every case given a goal within)\n" : " (a case is OVER_GOAL)\n");
  ok = ok && g_bounds_ok && g_goals_ok;
  vf::semihost::write(ok ? "bench PASS\n" : "bench FAIL\n");
  vf::semihost::exit(ok ? 0 : 1);
}
