#pragma once
// The built-in simulated plant of the self-test image: a Cartesian stage of
// three velocity-controlled axes with incremental encoders, and a hand that
// pushes the handle through a 6-channel force ADC. It implements the same
// HAL interfaces as the HIL link and the STM32 drivers, so the control tick
// cannot tell it from hardware. One call of advance() is one tick of the world.
#include "vf/hal/encoders.hpp"
#include "vf/hal/force_adc.hpp"
#include "vf/hal/motor_pwm.hpp"
#include "vf/types.hpp"

namespace vf::mps2 {

struct SimPlantConfig {
  Real metres_per_count = 1e-6F;    // encoder resolution
  Real axis_speed_mps = 0.02F;      // velocity at duty 1
  Real newtons_per_code = 1e-3F;    // force ADC scale (channels 0-2: fx, fy, fz)
  Real period_s = 1e-3F;
};

class SimPlant final : public hal::Encoders, public hal::ForceAdc, public hal::MotorPwm {
 public:
  explicit SimPlant(const SimPlantConfig& config) : config_(config) {}

  // The hand's force on the handle for the next ticks, N.
  void set_hand_force(const Vec3& f_n) { hand_force_n_ = f_n; }
  // Moves the stage by one period at the last commanded duty.
  void advance();
  const Vec3& position_m() const { return position_m_; }

  std::uint8_t read(std::uint32_t (&counts)[hal::kAxisCount]) override;
  std::uint8_t counter_bits() const override { return 32; }
  std::uint8_t read(std::int32_t (&codes)[hal::kMaxForceChannels]) override;
  std::uint8_t channel_count() const override { return 6; }
  void write(const float (&duty)[hal::kAxisCount]) override;
  void set_enabled(bool enabled) override { enabled_ = enabled; }
  void set_brake(bool engaged) override { brake_ = engaged; }

 private:
  SimPlantConfig config_;
  Vec3 position_m_ = Vec3::Zero();
  Vec3 duty_ = Vec3::Zero();
  Vec3 hand_force_n_ = Vec3::Zero();
  bool enabled_ = false;
  bool brake_ = true;
};

}  // namespace vf::mps2
