#pragma once
// The force sensor's ADC: raw channel codes, read once per tick. The runtime
// turns them into a wrench with the transducer's calibration matrix.
#include "vf/hal/limits.hpp"

namespace vf::hal {

enum ForceAdcStatus : std::uint8_t {
  kForceOk = 0,
  kForceSaturated = 1U << 0,  // a channel is at a rail of the converter
  kForceTimeout = 1U << 1,    // the conversion (or HIL frame) did not complete in time
};

class ForceAdc {
 public:
  // Fills codes[0..channel_count()) with signed raw codes. Returns a mask of
  // ForceAdcStatus bits.
  virtual std::uint8_t read(std::int32_t (&codes)[kMaxForceChannels]) = 0;
  virtual std::uint8_t channel_count() const = 0;

 protected:
  ~ForceAdc() = default;
};

}  // namespace vf::hal
