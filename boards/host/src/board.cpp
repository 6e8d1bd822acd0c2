#include "vf/board/host/board.hpp"

namespace vf::board::host {
namespace {

Board g_board;

}  // namespace

// A POSIX process's drivers need no bring-up: static construction leaves the
// stage at rest with the brake on and no link attached.
Board& initialize() { return g_board; }

runtime::ControllerConfig default_config(Real rate_hz) {
  const sim::StageSensing s;
  const sim::MassDamperParams plant;
  runtime::ControllerConfig c;
  c.rate_hz = rate_hz;
  for (runtime::EncoderAxis& a : c.sensing.axis) a.counts_per_m = static_cast<Real>(s.counts_per_m);
  c.sensing.calibration = runtime::SensingConfig::default_calibration() * static_cast<Real>(s.newtons_per_code / 1e-3);
  c.servo.newtons_per_duty.setConstant(static_cast<Real>(plant.newtons_per_duty));
  c.telemetry_decimation = static_cast<std::uint16_t>(rate_hz / 100);  // 100 Hz telemetry
  // A Linux process is not real-time: under load a tick can start tens of
  // milliseconds late, and the robot here is simulated in step with the
  // ticks, so a late tick cannot hurt it. Only a stall of 100 periods
  // latches; the device detector's worst_interval_s() shows how late any
  // tick was.
  c.safety.overrun_factor = 100;
  return c;
}

}  // namespace vf::board::host
