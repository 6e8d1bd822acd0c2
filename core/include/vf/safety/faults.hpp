#pragma once
// The faults the safety supervisor latches (docs/safety.md has the table:
// detector, threshold, reaction, test). A fault is one bit of a 32-bit mask,
// which is what Telemetry::faults and FaultReport::latched carry; its bit
// index is FaultReport::code. Bits 0..4 are the runtime's original
// vf::runtime::FaultBit values (checked by a static_assert in supervisor.cpp).
#include <cstddef>
#include <cstdint>

namespace vf::safety {

enum class Fault : std::uint8_t {
  Encoder = 0,            // the encoder driver reported a fault or a timeout
  ForceSaturated = 1,     // a force ADC code at (or within the margin of) a rail
  ForceTimeout = 2,       // the force ADC had no fresh sample this tick
  NonFinite = 3,          // NaN, inf or a value too large to compute with, anywhere
  WatchdogReset = 4,      // the last reset came from the watchdog (reported at start)
  ForceOutOfRange = 5,    // a force ADC code beyond the converter's range (garbage)
  ForceStale = 6,         // the force codes are frozen: bit-identical for too long
  VisionStale = 7,        // the vision measurement is older than about 3 frames
  VisionBadFrames = 8,    // too many frames with a bad CRC, version, length or id
  VisionSequence = 9,     // duplicated, out-of-order or gapped measurement numbers
  VisionTimestamp = 10,   // a measurement's capture time went backwards
  PathInvalid = 11,       // a path point (task or measurement) outside the workspace
  EncoderJump = 12,       // the position moved more in one tick than the stage can
  FollowingError = 13,    // the servo's |x_d - x| over its limit for too long
  LoopOverrun = 14,       // a tick started late (more than overrun_factor periods)
  ClockBackwards = 15,    // this node's monotonic clock went backwards
  WorkspaceExit = 16,     // the tool left the workspace box
  VelocityLimit = 17,     // |v_cmd| beyond the supervisor's velocity limit
  AccelerationLimit = 18, // |dv_cmd/dt| beyond the supervisor's acceleration limit
  HostSilence = 19,       // no valid frame from the host for too long while running
};
constexpr std::size_t kFaultCount = 20;
static_assert(kFaultCount <= 32, "faults are the bits of a 32-bit mask");

constexpr std::uint32_t fault_bit(Fault f) { return 1U << static_cast<std::uint8_t>(f); }
constexpr std::size_t fault_index(Fault f) { return static_cast<std::size_t>(f); }

// What the robot does while a fault is latched; the strongest reaction of
// all latched faults applies.
enum class Reaction : std::uint8_t {
  None = 0,
  // Stale vision in isotropic-slow safe mode: v = c f, isotropic, its norm
  // clamped to slow_speed_mps, so the surgeon can withdraw the tool slowly.
  IsotropicSlow = 1,
  // Zero velocity: the servo holds the set-point where it is (motors on).
  Hold = 2,
  // Severe: motors disabled, brake engaged, duty 0.
  Disable = 3,
};

// Fault::NonFinite's FaultRecord::axis says where: the source in the high
// nibble, the axis, channel or field index in the low nibble.
enum NonFiniteSource : std::uint8_t {
  kWherePosition = 0x00,
  kWhereVelocity = 0x10,
  kWhereForce = 0x20,
  kWhereMeasurement = 0x30,  // point 0-2, tangent 3-5, half-width 6
  kWhereCommand = 0x40,      // the fixture's velocity command
  kWhereDuty = 0x50,
  kWhereRequest = 0x60,      // a ParamSet, TaskUpload or CameraCalibration field
  kWherePath = 0x70,         // a path vertex coordinate
};

// Short stable name ("vision-stale"), for logs and vflink; "unknown" past the
// table.
const char* fault_name(std::size_t index);
// One line: what the detector saw.
const char* fault_cause(std::size_t index);
const char* reaction_name(Reaction r);

}  // namespace vf::safety
