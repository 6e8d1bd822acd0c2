#include "vf/safety/faults.hpp"

namespace vf::safety {
namespace {

struct FaultText {
  const char* name;
  const char* cause;
};

// Indexed by the Fault value: one row per fault, in order.
constexpr FaultText kFaultText[kFaultCount] = {
    {"encoder", "the encoder driver reported a fault or a timeout"},
    {"force-saturated", "a force ADC code at a rail of the converter"},
    {"force-timeout", "the force ADC had no fresh sample"},
    {"non-finite", "a value that is NaN, infinite or too large to compute with"},
    {"watchdog-reset", "the last reset was caused by the watchdog"},
    {"force-out-of-range", "a force ADC code beyond the converter's range"},
    {"force-stale", "the force codes are frozen (bit-identical for too long)"},
    {"vision-stale", "the vision measurement is older than about 3 frames"},
    {"vision-bad-frames", "too many frames with a bad CRC, version, length or id"},
    {"vision-sequence", "duplicated, out-of-order or gapped measurement numbers"},
    {"vision-timestamp", "a measurement's capture time went backwards"},
    {"path-invalid", "a path point outside the workspace"},
    {"encoder-jump", "the position moved more in one tick than the stage can"},
    {"following-error", "the servo's following error over its limit"},
    {"loop-overrun", "a control tick started late"},
    {"clock-backwards", "the monotonic clock went backwards"},
    {"workspace-exit", "the tool left the workspace box"},
    {"velocity-limit", "a velocity command beyond its limit"},
    {"acceleration-limit", "an acceleration command beyond its limit"},
    {"host-silence", "no valid frame from the host for too long"},
};

}  // namespace

const char* fault_name(std::size_t index) { return index < kFaultCount ? kFaultText[index].name : "unknown"; }

const char* fault_cause(std::size_t index) { return index < kFaultCount ? kFaultText[index].cause : "unknown"; }

const char* reaction_name(Reaction r) {
  switch (r) {
    case Reaction::None: return "none";
    case Reaction::IsotropicSlow: return "isotropic-slow";
    case Reaction::Hold: return "hold";
    case Reaction::Disable: return "disable";
  }
  return "unknown";
}

}  // namespace vf::safety
