#pragma once
// Incremental encoders: the raw counter of each axis, read once per tick.
#include "vf/hal/limits.hpp"

namespace vf::hal {

// Status bits of one read (a bit mask, so a driver can report several).
enum EncoderStatus : std::uint8_t {
  kEncoderOk = 0,
  kEncoderFault = 1U << 0,     // the counter or its signals failed (index error, line break)
  kEncoderTimeout = 1U << 1,   // no fresh sample (a HIL frame did not arrive in time)
};

class Encoders {
 public:
  // Fills counts[0..kAxisCount) with the raw hardware counters. Only the low
  // `counter_bits()` bits of each are meaningful: the counter wraps there,
  // and the runtime unwraps it. Returns a mask of EncoderStatus bits.
  virtual std::uint8_t read(std::uint32_t (&counts)[kAxisCount]) = 0;
  // Width of the hardware counter, 16 or 32 bits.
  virtual std::uint8_t counter_bits() const = 0;

 protected:
  ~Encoders() = default;
};

}  // namespace vf::hal
