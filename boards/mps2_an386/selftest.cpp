// Self-test image (mps2_an386-selftest.elf): the firmware's control tick,
// driven by SysTick, closes the loop around the built-in simulated plant. A
// hand pushes along a straight path and sideways; the curve fixture must carry
// the tool along the path and hold it near it. Pass/fail is the semihosting
// exit code, so CTest runs it under QEMU.
#include "board.hpp"
#include "sim_plant.hpp"

#include "vf/cortex_m/registers.hpp"
#include "vf/cortex_m/semihosting.hpp"
#include "vf/cortex_m/startup.hpp"
#include "vf/fixture.hpp"

#include <cmath>

namespace {

using vf::Real;
using vf::Vec3;

constexpr std::size_t kPathVertices = 64;
constexpr std::uint32_t kTicks = 2000;  // 2 s at 1 kHz
constexpr Real kPeriod_s = 1.0F / static_cast<Real>(vf::board::kControlRateHz);

struct Loop {
  vf::mps2::SimPlant plant{vf::mps2::SimPlantConfig{}};
  vf::PathBuffer<kPathVertices> path;
  vf::ClosestPointTrackerBuffer<kPathVertices> tracker;
  vf::VirtualFixture fixture{vf::FixtureConfig{}, &path, &tracker};
  Vec3 x_ref_m = Vec3::Zero();
  Real max_lateral_error_m = 0;
};

Loop g_loop;

// One control tick: sense, fixture (eq. 6, 31-32), servo, PWM.
void control_tick(void* context) {
  Loop& loop = *static_cast<Loop*>(context);
  const vf::mps2::SimPlantConfig plant_config{};
  std::uint32_t counts[vf::hal::kAxisCount];
  std::int32_t codes[vf::hal::kMaxForceChannels];
  (void)loop.plant.read(counts);
  (void)loop.plant.read(codes);
  vf::FixtureInput in;
  for (Eigen::Index i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    in.x_a[i] = static_cast<Real>(static_cast<std::int32_t>(counts[k])) * plant_config.metres_per_count;
    in.f[i] = static_cast<Real>(codes[k]) * plant_config.newtons_per_code;
  }
  const vf::FixtureOutput out = loop.fixture.step(in);
  // Velocity servo: feed-forward of v plus a proportional pull to the
  // integrated reference, so encoder quantisation does not accumulate.
  constexpr Real kP_per_s = 50.0F;
  loop.x_ref_m += kPeriod_s * out.v;
  const Vec3 v_servo = out.v + kP_per_s * (loop.x_ref_m - in.x_a);
  float duty[vf::hal::kAxisCount];
  for (Eigen::Index i = 0; i < 3; ++i) {
    duty[static_cast<std::size_t>(i)] = v_servo[i] / plant_config.axis_speed_mps;
  }
  loop.plant.write(duty);
  loop.plant.advance();
  const Real lateral = std::fabs(loop.plant.position_m().y());
  if (lateral > loop.max_lateral_error_m) loop.max_lateral_error_m = lateral;
}

void say(const char* label, Real value_um) {
  vf::semihost::write(label);
  vf::semihost::write_unsigned(static_cast<unsigned long>(std::lround(value_um)));
  vf::semihost::write(" um\n");
}

}  // namespace

int main() {
  vf::board::initialize();
  for (std::size_t i = 0; i < kPathVertices; ++i) {
    (void)g_loop.path.append(
        Vec3(0.1F * static_cast<Real>(i) / static_cast<Real>(kPathVertices - 1), 0, 0));
  }
  vf::FixtureConfig config;
  config.kind = vf::FixtureKind::Curve;
  config.admittance = {0.005F, 0.1F};
  config.k_d = 300;
  config.scaling.v_max = 0.015F;
  g_loop.fixture = vf::VirtualFixture(config, &g_loop.path, &g_loop.tracker);
  g_loop.plant.set_enabled(true);
  g_loop.plant.set_brake(false);
  g_loop.plant.set_hand_force(Vec3(2.0F, 0.5F, 0.0F));

  vf::board::start_control_tick(control_tick, &g_loop);
  vf::cortex_m::enable_interrupts();
  while (vf::board::control_ticks() < kTicks) vf::cortex_m::wait_for_interrupt();
  vf::board::stop_control_tick();

  // Expected: |v| = c |f_t| = 0.01 m/s along x for 2 s (20 mm); the sideways
  // 0.5 N, scaled by c_tau = 0.1 and opposed by k_d e, leaves well under 1 mm.
  const Real advanced_m = g_loop.plant.position_m().x();
  say("selftest advanced_x=", advanced_m * 1e6F);
  say("selftest max_lateral_error=", g_loop.max_lateral_error_m * 1e6F);
  vf::semihost::write("selftest stack_high_water_bytes=");
  vf::semihost::write_unsigned(vf::cortex_m::stack_high_water_bytes());
  vf::semihost::write("\n");
  const bool ok = advanced_m > 0.018F && advanced_m < 0.022F && g_loop.max_lateral_error_m < 1e-3F;
  vf::semihost::write(ok ? "selftest PASS\n" : "selftest FAIL\n");
  vf::semihost::exit(ok ? 0 : 1);
}
