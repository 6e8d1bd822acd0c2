#include "vf/safety/actuation_gate.hpp"

namespace vf::safety {

Actuation actuation(bool running, bool faulted, bool was_running, bool motors_on, Reaction reaction) {
  Actuation a;
  a.hold = faulted && reaction != Reaction::Disable && (was_running || motors_on);
  a.drive = running || a.hold;
  return a;
}

}  // namespace vf::safety
