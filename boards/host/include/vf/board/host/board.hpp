#pragma once
// The host board in one header: a Linux process that runs the same runtime
// as the firmware, with its host link on a pty, socket or tty and the paper's
// plant (eq. (16)) as its built-in robot. The driver objects are statics of
// board.cpp; this is the one place that hands them out.
#include "vf/board/host/host_clock.hpp"
#include "vf/board/host/mass_damper_stage.hpp"
#include "vf/board/host/posix_serial_port.hpp"
#include "vf/closest_point.hpp"
#include "vf/hal/hal.hpp"
#include "vf/runtime/controller.hpp"

namespace vf::board::host {

constexpr Real kControlRateHz = 1000;
constexpr std::size_t kPathCapacity = 1024;

MassDamperStage& stage();
PosixSerialPort& host_link();
MonotonicClock& clock();
HostWatchdog& watchdog();
Path& path();
ClosestPointTracker& tracker();
hal::Devices devices();

// The runtime configuration that matches the built-in stage (encoder
// resolution, force scale, motor constant) at `rate_hz`.
runtime::ControllerConfig default_config(Real rate_hz = kControlRateHz);
StageConfig stage_config(Real rate_hz = kControlRateHz);

}  // namespace vf::board::host
