#include "vf/board/host/board.hpp"

namespace vf::board::host {
namespace {

MassDamperStage g_stage(stage_config());
PosixSerialPort g_host_link;
MonotonicClock g_clock;
HostWatchdog g_watchdog;
PathBuffer<kPathCapacity> g_path;
ClosestPointTrackerBuffer<kPathCapacity> g_tracker;

}  // namespace

MassDamperStage& stage() { return g_stage; }
PosixSerialPort& host_link() { return g_host_link; }
MonotonicClock& clock() { return g_clock; }
HostWatchdog& watchdog() { return g_watchdog; }
Path& path() { return g_path; }
ClosestPointTracker& tracker() { return g_tracker; }

hal::Devices devices() { return {g_stage, g_stage, g_stage, g_host_link, g_clock, g_watchdog}; }

StageConfig stage_config(Real rate_hz) {
  StageConfig s;
  s.period_s = 1 / rate_hz;
  return s;
}

runtime::ControllerConfig default_config(Real rate_hz) {
  const StageConfig s = stage_config(rate_hz);
  runtime::ControllerConfig c;
  c.rate_hz = rate_hz;
  for (runtime::EncoderAxis& a : c.sensing.axis) a.counts_per_m = s.counts_per_m;
  c.sensing.calibration = runtime::SensingConfig::default_calibration() * (s.newtons_per_code / 1e-3F);
  c.servo.newtons_per_duty.setConstant(s.newtons_per_duty);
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
