#pragma once
// The independent watchdog: the runtime kicks it once per completed tick.
namespace vf::hal {

class Watchdog {
 public:
  virtual void kick() = 0;
  // True when the last reset was caused by this watchdog (reported at start).
  virtual bool caused_last_reset() const = 0;

 protected:
  ~Watchdog() = default;
};

}  // namespace vf::hal
