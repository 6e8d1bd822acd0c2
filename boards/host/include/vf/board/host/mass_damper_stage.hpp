#pragma once
// The host board's built-in robot: the paper's plant, eq. (16), per axis
//   m x'' + b x' = f_h + F_motor,   F_motor = newtons_per_duty * duty,
// behind encoders (quantised to counts) and a 6-channel force ADC that reads
// the hand force f_h plus a bias (so that tare has something to remove).
// It implements the same HAL interfaces as real drivers or the HIL link, so
// the runtime cannot tell it from hardware. advance() is one tick of the world
// (semi-implicit Euler, which is stable for any damping at these rates).
#include "vf/hal/encoders.hpp"
#include "vf/hal/force_adc.hpp"
#include "vf/hal/motor_pwm.hpp"
#include "vf/types.hpp"

namespace vf::board::host {

struct StageConfig {
  Real mass_kg = 0.5F;
  Real damping_ns_per_m = 5.0F;
  Real newtons_per_duty = 20.0F;   // must match the servo's newtons_per_duty
  Real counts_per_m = 1.0e6F;      // must match the sensing configuration
  Real newtons_per_code = 1.0e-3F;  // channels 0-2: fx, fy, fz (the default calibration)
  std::int32_t force_bias_codes = 37;
  Real period_s = 1e-3F;
};

class MassDamperStage final : public hal::Encoders, public hal::ForceAdc, public hal::MotorPwm {
 public:
  explicit MassDamperStage(const StageConfig& config) : config_(config) {}

  void set_hand_force(const Vec3& f_n) { hand_force_n_ = f_n; }
  void advance();
  const Vec3& position_m() const { return x_m_; }
  const Vec3& velocity_mps() const { return v_mps_; }

  std::uint8_t read(std::uint32_t (&counts)[hal::kAxisCount]) override;
  std::uint8_t counter_bits() const override { return 32; }
  std::uint8_t read(std::int32_t (&codes)[hal::kMaxForceChannels]) override;
  std::uint8_t channel_count() const override { return 6; }
  void write(const float (&duty)[hal::kAxisCount]) override;
  void set_enabled(bool enabled) override { enabled_ = enabled; }
  void set_brake(bool engaged) override { brake_ = engaged; }

 private:
  StageConfig config_;
  Vec3 x_m_ = Vec3::Zero();
  Vec3 v_mps_ = Vec3::Zero();
  Vec3 duty_ = Vec3::Zero();
  Vec3 hand_force_n_ = Vec3::Zero();
  bool enabled_ = false;
  bool brake_ = true;
};

}  // namespace vf::board::host
