// Self-test image (mps2_an386-selftest.elf): the firmware's whole runtime --
// host link on UART0, sense, fixture, scaling, eq. (16) servo, PWM,
// telemetry, watchdog -- ticks from SysTick at 1 kHz around the sim board's
// eq. (16) stage (vf::board::sim::SimStage: its encoders, force sensor and
// motors are memory drivers). A hand pushes along a straight
// 1,024-vertex path and sideways; the curve fixture must carry the tool along
// the path and hold it near it, with no fault. Pass/fail is the semihosting
// exit code, so CTest runs it under QEMU. Its sizes are the board's firmware
// figures (docs/benchmarks.md).
#include "board.hpp"

#include "vf/board/sim/stage.hpp"
#include "vf/cortex_m/registers.hpp"
#include "vf/cortex_m/semihosting.hpp"
#include "vf/cortex_m/startup.hpp"
#include "vf/link/runtime.hpp"

#include <cmath>
#include <new>

namespace {

using vf::Real;
using vf::Vec3;

constexpr std::uint32_t kTareTicks = 200;  // hand off the handle: tare (100) and settle
constexpr std::uint32_t kTicks = 2200;     // then 2 s of pushing
constexpr double kHandForceX_n = 2.0;
constexpr double kHandForceY_n = 0.5;
constexpr double kPeriod_s = 1.0 / vf::board::kControlRateHz;

vf::PathBuffer<vf::kDefaultPathCapacity> g_path;
vf::ClosestPointTrackerBuffer<vf::kDefaultPathCapacity> g_tracker;
vf::board::sim::SimStage g_stage;
Real g_max_lateral_error_m = 0;
alignas(vf::runtime::Runtime) unsigned char g_runtime_storage[sizeof(vf::runtime::Runtime)];


void control_tick(void* context) {
  auto& runtime = *static_cast<vf::runtime::Runtime*>(context);
  const std::uint32_t tick = vf::cortex_m::control_tick().ticks();
  const bool pushing = tick >= kTareTicks;
  g_stage.set_hand_force_n(pushing ? kHandForceX_n : 0.0, pushing ? kHandForceY_n : 0.0, 0.0);
  runtime.tick();
  g_stage.advance(kPeriod_s);
  const auto lateral = static_cast<Real>(std::fabs(g_stage.position_m(1)));
  if (lateral > g_max_lateral_error_m) g_max_lateral_error_m = lateral;
}

void say(const char* label, unsigned long value, const char* unit) {
  vf::semihost::write(label);
  vf::semihost::write_unsigned(value);
  vf::semihost::write(unit);
}

}  // namespace

int main() {
  vf::board::Board& board = vf::board::initialize();
  for (std::size_t i = 0; i < vf::kDefaultPathCapacity; ++i) {
    const Real x = 0.09F * static_cast<Real>(i) / static_cast<Real>(vf::kDefaultPathCapacity - 1);
    (void)g_path.append(Vec3(x, 0, 0));
  }
  const vf::hal::Devices devices{g_stage.encoders, g_stage.force, g_stage.motors, board.host_link,
                                 vf::board::control_tick(), board.watchdog};
  // The runtime is large (the controller holds whole fixture and task
  // configurations): static storage, not the stack.
  auto& runtime = *new (g_runtime_storage) vf::runtime::Runtime(devices, g_path, g_tracker);
  // On the stack (it has room, see the linker script): static storage would
  // keep a second copy of what the controller copies anyway.
  vf::runtime::ControllerConfig config;
  config.rate_hz = static_cast<Real>(vf::board::kControlRateHz);
  config.fixture.kind = vf::FixtureKind::Curve;
  config.fixture.admittance = {0.005F, 0.1F};
  config.fixture.k_d = 300;
  config.fixture.scaling.v_max = 0.015F;
  const vf::ConfigError e = runtime.configure(config);
  if (!e.ok()) {
    vf::semihost::write("selftest FAIL: configuration rejected: ");
    vf::semihost::write(e.field);
    vf::semihost::write(" ");
    vf::semihost::write(e.problem);
    vf::semihost::write("\n");
    vf::semihost::exit(2);
  }
  (void)runtime.controller().command(vf::runtime::RunCommand::Start);

  vf::board::start_watchdog();
  vf::board::start_control_tick(control_tick, &runtime);
  vf::cortex_m::enable_interrupts();
  while (vf::board::control_tick().ticks() < kTicks) vf::cortex_m::wait_for_interrupt();
  vf::board::control_tick().stop();

  // Expected: |v| = c |f_t| = 0.01 m/s along x for 2 s, less the servo's and
  // the force filter's lag; the sideways 0.5 N, scaled by c_tau = 0.1 and
  // opposed by k_d e, leaves well under 1 mm.
  const vf::runtime::StateRecord& state = runtime.controller().state();
  const auto advanced_m = static_cast<Real>(g_stage.position_m(0));
  say("selftest advanced_x_um=", static_cast<unsigned long>(std::lround(advanced_m * 1e6F)), "\n");
  say("selftest max_lateral_error_um=", static_cast<unsigned long>(std::lround(g_max_lateral_error_m * 1e6F)), "\n");
  say("selftest faults=", state.faults, "\n");
  say("selftest late_ticks=", runtime.controller().device_detector().late_ticks(), "\n");
  say("selftest sizeof_runtime_bytes=", sizeof(vf::runtime::Runtime), "\n");
  say("selftest stack_high_water_bytes=", vf::cortex_m::stack_high_water_bytes(), "");
  say(" of ", vf::cortex_m::stack_size_bytes(), "\n");
  const bool ok = state.run_state == vf::runtime::RunState::Running && state.faults == 0 &&
                  advanced_m > 0.015F && advanced_m < 0.021F && g_max_lateral_error_m < 5e-4F;
  vf::semihost::write(ok ? "selftest PASS\n" : "selftest FAIL\n");
  vf::semihost::exit(ok ? 0 : 1);
}
