#pragma once
// The one fault latch. Every detector reports into it; it keeps each fault
// latched until an explicit ClearFault, records the first cause of each, and
// gives the reaction of what is latched (the strongest applies). A clear is
// evaluated against the last completed tick: it succeeds only when no
// detector fired in it or since. It never recovers on its own.
#include "vf/safety/faults.hpp"
#include "vf/safety/safety_config.hpp"

namespace vf::safety {

// Where and what, for one latched fault (FaultReport's tick, axis, value).
struct FaultRecord {
  std::uint32_t tick = 0;    // the tick that detected it (or, between ticks, the next one)
  std::uint8_t axis = 0xFF;  // axis or channel, 0xFF when not specific
  float value = 0;           // the offending value (a count, a time, a coordinate)
};

struct LatchCounters {
  std::uint32_t detections[kFaultCount] = {};  // every detection, latched or not
  std::uint32_t clears_requested = 0;
  std::uint32_t clears_refused = 0;            // the next tick's data were not fresh and valid
};

class FaultLatch {
 public:
  // Stale vision's reaction depends on the safe mode.
  void configure(VisionSafeMode vision_safe_mode);
  // Forgets which detectors fired and that a tick ran (after a
  // reconfiguration); keeps latched faults.
  void reset_history();

  void begin_tick(std::uint32_t tick) {
    tick_ = tick;
    in_tick_ = true;
    ticked_ = true;
  }
  // Closes the tick: what fired in it decides whether a clear may succeed.
  void end_tick() {
    in_tick_ = false;
    last_active_ = active_;
    active_ = 0;
  }

  // A detector fired on this tick's data (or, between ticks, on a request).
  void detect(Fault f, std::uint8_t axis, float value);
  // Latches a past event reported from outside (the watchdog reset at
  // start); it does not count as a detector firing on this tick's data.
  void report(Fault f, std::uint8_t axis = 0xFF, float value = 0);
  // ClearFault: clears every latched fault when no detector fired in the
  // last completed tick or since; false (nothing cleared) otherwise.
  bool request_clear();

  std::uint32_t latched() const { return latched_; }
  // Bits latched since the last take_new_faults() (one per tick).
  std::uint32_t take_new_faults() {
    const std::uint32_t n = new_;
    new_ = 0;
    return n;
  }
  // Detectors that fired in the last completed tick or since.
  std::uint32_t active() const { return active_ | last_active_; }
  // Nothing latched is every tick's case: no walk over the faults then.
  Reaction reaction() const { return latched_ == 0 ? Reaction::None : latched_reaction(); }
  // The reaction one fault alone would have.
  Reaction reaction_of(Fault f) const;
  const FaultRecord& record(Fault f) const { return records_[fault_index(f)]; }
  const FaultRecord& record(std::size_t index) const { return records_[index < kFaultCount ? index : 0]; }
  const LatchCounters& counters() const { return counters_; }

 private:
  Reaction latched_reaction() const;

  VisionSafeMode vision_safe_mode_ = VisionSafeMode::Stop;
  std::uint32_t tick_ = 0;
  bool in_tick_ = false;
  bool ticked_ = false;            // a tick ran since the configuration
  std::uint32_t latched_ = 0;
  std::uint32_t new_ = 0;
  std::uint32_t active_ = 0;       // detectors that fired since the last end_tick()
  std::uint32_t last_active_ = 0;  // ... in the last completed tick
  FaultRecord records_[kFaultCount];
  LatchCounters counters_;
};

// The floats of one request (a ParamSet, a TaskUpload part, a camera
// calibration), checked in order as they are added: any that cannot be
// computed with refuses the request, and the first of them is named
// (Fault::NonFinite, FaultRecord::axis = kWhereRequest | (index & 0x0F)).
class RequestCheck {
 public:
  void add(const float* values, std::size_t count);
  template <std::size_t N>
  void add(const float (&values)[N]) {
    add(values, N);
  }
  bool ok() const { return ok_; }
  std::size_t count() const { return count_; }          // values added so far
  std::size_t bad_index() const { return bad_index_; }  // the first bad value's index
  // Latches Fault::NonFinite for the first bad value, if any; returns ok().
  bool finish(FaultLatch& latch) const;

 private:
  bool ok_ = true;
  std::size_t count_ = 0;
  std::size_t bad_index_ = 0;
  float bad_value_ = 0;
};

}  // namespace vf::safety
