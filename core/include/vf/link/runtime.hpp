#pragma once
// The whole loop from a board's devices: one tick() per control period does
//   host link in -> sense -> vision -> fixture -> scaling -> servo -> PWM
//   -> telemetry out -> watchdog kick.
// A board owns the driver objects, the path and tracker storage and one
// Runtime, and calls tick() from its timer (or a host loop).
#include "vf/hal/hal.hpp"
#include "vf/link/host_link.hpp"

namespace vf::runtime {

class Runtime {
 public:
  Runtime(const hal::Devices& devices, Path& path, ClosestPointTracker& tracker)
      : devices_(devices), controller_(path, tracker), link_(controller_, path) {}
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Configures the controller; a watchdog reset is latched as a fault.
  ConfigError configure(const ControllerConfig& config);
  void tick();

  Controller& controller() { return controller_; }
  const Controller& controller() const { return controller_; }
  HostLink& link() { return link_; }

 private:
  hal::Devices devices_;
  Controller controller_;
  HostLink link_;
};

}  // namespace vf::runtime
