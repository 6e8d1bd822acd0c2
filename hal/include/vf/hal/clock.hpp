#pragma once
// Monotonic time.
#include <cstdint>

namespace vf::hal {

class Clock {
 public:
  // Microseconds since an arbitrary start; never goes backwards. 64 bits:
  // it does not wrap in the life of the machine.
  virtual std::uint64_t now_us() const = 0;

 protected:
  ~Clock() = default;
};

}  // namespace vf::hal
