#pragma once
// Motor drive: a signed duty per axis, plus enable and brake.
#include "vf/hal/limits.hpp"

namespace vf::hal {

class MotorPwm {
 public:
  // duty[i] in [-1, 1]; the sign selects the direction. The runtime clamps
  // before calling, a driver clamps again (it must never trust its input).
  virtual void write(const float (&duty)[kAxisCount]) = 0;
  // Disabled bridges produce no torque whatever the duty.
  virtual void set_enabled(bool enabled) = 0;
  // Engage the holding brake (or short the windings where there is none).
  virtual void set_brake(bool engaged) = 0;

 protected:
  ~MotorPwm() = default;
};

}  // namespace vf::hal
