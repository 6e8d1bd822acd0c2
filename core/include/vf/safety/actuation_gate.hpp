#pragma once
// Stage 6 of the tick, the actuation gate: whether the motors may be driven,
// and with what. While a fault is latched the robot holds (zero velocity,
// or isotropic slow) with the servo if the motors are on, or, for a severe
// fault, the motors are disabled and the brake engaged.
#include "vf/safety/faults.hpp"

namespace vf::safety {

struct Actuation {
  bool drive = false;  // the servo drives the motors
  bool hold = false;   // ... with the safe command of `reaction`, not the fixture's
};

// running: the run state is Running; faulted: a fault is latched (the run
// state is Fault); motors_on: they were enabled after the last tick.
// Every tick: inline.
inline Actuation actuation(bool running, bool faulted, bool was_running, bool motors_on, Reaction reaction) {
  Actuation a;
  a.hold = faulted && reaction != Reaction::Disable && (was_running || motors_on);
  a.drive = running || a.hold;
  return a;
}

}  // namespace vf::safety
