#include "vf/safety/fault_latch.hpp"

#include "vf/saturating.hpp"

namespace vf::safety {
namespace {

Reaction severity(std::size_t index, VisionSafeMode vision_mode) {
  switch (static_cast<Fault>(index)) {
    // A sensor that cannot be trusted: the servo cannot hold on it (encoder)
    // or the operator's intent is unknown (force); timing is broken.
    case Fault::Encoder:
    case Fault::ForceSaturated:
    case Fault::ForceTimeout:
    case Fault::ForceOutOfRange:
    case Fault::ForceStale:
    case Fault::NonFinite:
    case Fault::WatchdogReset:
    case Fault::EncoderJump:
    case Fault::FollowingError:
    case Fault::LoopOverrun:
    case Fault::ClockBackwards:
      return Reaction::Disable;
    case Fault::VisionStale:
      return vision_mode == VisionSafeMode::IsotropicSlow ? Reaction::IsotropicSlow : Reaction::Hold;
    // The sensors are good, the reference or the command is not: the servo
    // holds the position it has.
    case Fault::VisionBadFrames:
    case Fault::VisionSequence:
    case Fault::VisionTimestamp:
    case Fault::PathInvalid:
    case Fault::WorkspaceExit:
    case Fault::VelocityLimit:
    case Fault::AccelerationLimit:
    case Fault::HostSilence:
      return Reaction::Hold;
  }
  return Reaction::Disable;  // unreachable for a valid index; the safe answer otherwise
}

}  // namespace

void FaultLatch::configure(VisionSafeMode vision_safe_mode) {
  vision_safe_mode_ = vision_safe_mode;
  reset_history();
}

void FaultLatch::reset_history() {
  active_ = 0;
  last_active_ = 0;
  ticked_ = false;
}

void FaultLatch::detect(Fault f, std::uint8_t axis, float value) {
  const std::size_t i = fault_index(f);
  const std::uint32_t bit = fault_bit(f);
  active_ |= bit;
  saturating_add(counters_.detections[i]);
  if ((latched_ & bit) != 0) return;  // the first cause stays on record
  latched_ |= bit;
  new_ |= bit;
  // Between ticks (the host link's poll), the tick that acts on it.
  records_[i].tick = in_tick_ ? tick_ : tick_ + 1;
  records_[i].axis = axis;
  records_[i].value = value;
}

void FaultLatch::report(Fault f, std::uint8_t axis, float value) {
  const std::uint32_t active = active_;
  detect(f, axis, value);
  active_ = active;
}

bool FaultLatch::request_clear() {
  saturating_add(counters_.clears_requested);
  if (latched_ == 0) return true;  // nothing to clear
  // No tick yet since the configuration: no fresh data to clear with.
  if (!ticked_ || active() != 0) {
    saturating_add(counters_.clears_refused);
    return false;
  }
  latched_ = 0;
  new_ = 0;
  return true;
}

Reaction FaultLatch::latched_reaction() const {
  Reaction r = Reaction::None;
  for (std::size_t i = 0; i < kFaultCount; ++i) {
    if ((latched_ & (1U << i)) == 0) continue;
    const Reaction s = severity(i, vision_safe_mode_);
    if (static_cast<std::uint8_t>(s) > static_cast<std::uint8_t>(r)) r = s;
  }
  return r;
}

Reaction FaultLatch::reaction_of(Fault f) const { return severity(fault_index(f), vision_safe_mode_); }

void RequestCheck::add(const float* values, std::size_t n) {
  // bound: kMaxVerticesPerChunk x 3 values, the largest a caller passes
  for (std::size_t i = 0; i < n; ++i, ++count_) {
    if (!is_computable(values[i]) && ok_) {
      ok_ = false;
      bad_index_ = count_;
      bad_value_ = values[i];
    }
  }
}

bool RequestCheck::finish(FaultLatch& latch) const {
  if (!ok_) latch.detect(Fault::NonFinite, static_cast<std::uint8_t>(kWhereRequest | (bad_index_ & 0x0FU)), bad_value_);
  return ok_;
}

}  // namespace vf::safety
