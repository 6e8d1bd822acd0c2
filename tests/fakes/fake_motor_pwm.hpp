#pragma once
// Test double of vf::hal::MotorPwm: records what the runtime commanded.
#include "vf/hal/motor_pwm.hpp"

namespace vf_test {

class FakeMotorPwm final : public vf::hal::MotorPwm {
 public:
  void write(const float (&duty)[vf::hal::kAxisCount]) override {
    for (std::size_t i = 0; i < vf::hal::kAxisCount; ++i) duty_[i] = duty[i];
    ++writes_;
  }
  void set_enabled(bool enabled) override { enabled_ = enabled; }
  void set_brake(bool engaged) override { brake_ = engaged; }

  float duty(std::size_t axis) const { return duty_[axis]; }
  bool enabled() const { return enabled_; }
  bool brake() const { return brake_; }
  std::size_t writes() const { return writes_; }

 private:
  float duty_[vf::hal::kAxisCount] = {};
  bool enabled_ = false;
  bool brake_ = true;
  std::size_t writes_ = 0;
};

}  // namespace vf_test
