#pragma once
// The host board's clock and watchdog.
#include "vf/hal/clock.hpp"
#include "vf/hal/watchdog.hpp"

namespace vf::board::host {

// CLOCK_MONOTONIC in microseconds.
class MonotonicClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override;
};

// A host process has no hardware watchdog; the supervisor of a host run is
// whoever launched it. Counts kicks so a test can see the loop is alive.
class HostWatchdog final : public hal::Watchdog {
 public:
  void kick() override { ++kicks_; }
  bool caused_last_reset() const override { return false; }
  unsigned long kicks() const { return kicks_; }

 private:
  unsigned long kicks_ = 0;
};

}  // namespace vf::board::host
