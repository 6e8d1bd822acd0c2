#pragma once
// The sim board (after ArduPilot's SITL board): every device in memory
// (memory_drivers.hpp), driven by a simulated plant (plant.hpp). The same
// shape as the hardware boards: a Board of driver objects, handed to the
// runtime by devices(), and initialize(). A simulator with several worlds
// at once (vfsim's study threads) makes one Board per world; an image or a
// tool with one world takes the static one initialize() returns.
#include "vf/board/sim/memory_drivers.hpp"
#include "vf/board/sim/plant.hpp"

namespace vf::board::sim {

struct Board {
  MemoryEncoders encoders;
  MemoryForceAdc force;
  MemoryMotorPwm motors;
  MemorySerialPort host_link;
  SimClock clock;
  SimWatchdog watchdog;

  hal::Devices devices() { return hal::Devices{encoders, force, motors, host_link, clock, watchdog}; }
};

// The static board, its drivers in their power-up state (bridges disabled,
// brake on, nothing received, time 0).
Board& initialize();

}  // namespace vf::board::sim
