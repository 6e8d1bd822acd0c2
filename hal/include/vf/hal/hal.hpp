#pragma once
// Every device interface of the runtime, and the bundle a board hands to it.
#include "vf/hal/clock.hpp"
#include "vf/hal/encoders.hpp"
#include "vf/hal/force_adc.hpp"
#include "vf/hal/motor_pwm.hpp"
#include "vf/hal/serial_port.hpp"
#include "vf/hal/watchdog.hpp"

namespace vf::hal {

// References to a board's driver objects (which are statics of the board).
// Not a global: the board builds one and passes it to the runtime.
struct Devices {
  Encoders& encoders;
  ForceAdc& force;
  MotorPwm& motors;
  SerialPort& host_link;
  Clock& clock;
  Watchdog& watchdog;
};

}  // namespace vf::hal
