#pragma once
// The host board in one header: a Linux process that runs the same runtime
// as the firmware, with its host link on a pty, socket or tty and the sim
// board's eq. (16) stage (vf::board::sim::SimStage) as its built-in robot.
// The same shape as every board: a Board of driver objects, handed to the
// runtime by devices(), and initialize().
#include "vf/board/host/host_clock.hpp"
#include "vf/board/host/posix_serial_port.hpp"
#include "vf/board/sim/stage.hpp"
#include "vf/closest_point.hpp"
#include "vf/hal/hal.hpp"
#include "vf/runtime/controller.hpp"

namespace vf::board::host {

constexpr Real kControlRateHz = 1000;
constexpr std::size_t kPathCapacity = 1024;

struct Board {
  sim::SimStage stage;
  PosixSerialPort host_link;
  MonotonicClock clock;
  HostWatchdog watchdog;
  PathBuffer<kPathCapacity> path;
  ClosestPointTrackerBuffer<kPathCapacity> tracker;

  hal::Devices devices() {
    return hal::Devices{stage.encoders, stage.force, stage.motors, host_link, clock, watchdog};
  }
};

// The static board: the stage at rest with the brake on, no link attached.
// Call first thing in main().
Board& initialize();

// The runtime configuration that matches the built-in stage (encoder
// resolution, force scale, motor constant) at `rate_hz`.
runtime::ControllerConfig default_config(Real rate_hz = kControlRateHz);

}  // namespace vf::board::host
