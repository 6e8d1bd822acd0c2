#pragma once
// The simulated plant behind the sim board's drivers: what the motors drive
// and the sensors see. One interface for every simulated robot: the paper's
// mass-damper stage below (the fault injector, the host firmware, the
// on-target self-test and benchmark) and the world's detailed robot
// (host_sim/world/robot.hpp: screw, friction, backlash, compliance).
// Double precision: the plant is physics, not firmware.
#include "vf/board/sim/memory_drivers.hpp"

#include <cstddef>

namespace vf::board::sim {

// What the motors do to the plant over a step, as the PWM driver holds it.
struct Actuation {
  double duty[hal::kAxisCount] = {0, 0, 0};  // [-1, 1]
  bool enabled = false;                      // bridges on: duty becomes force
  bool brake = true;                         // holding brake engaged
};
Actuation actuation(const MemoryMotorPwm& motors);

class Plant {
 public:
  // One step of dt_s with the actuation and the operator's hand force on
  // the handle (N, base frame) held over it.
  virtual void step(const Actuation& a, const double (&hand_force_n)[hal::kAxisCount], double dt_s) = 0;
  // Where the encoder of `axis` sees it, m, and its speed, m/s.
  virtual double position_m(std::size_t axis) const = 0;
  virtual double velocity_mps(std::size_t axis) const = 0;

 protected:
  ~Plant() = default;
};

// The paper's plant, eq. (16), per axis: m x'' + b x' = f_h + F_motor with
// F_motor = newtons_per_duty * duty when the bridges are enabled; the
// holding brake is friction of up to brake_force_n, which stops the axis
// and cannot reverse it. Semi-implicit Euler (stable for any damping at
// these rates).
struct MassDamperParams {
  double mass_kg = 0.5;
  double damping_ns_per_m = 5;
  double newtons_per_duty = 20;  // = the servo's default newtons_per_duty
  double brake_force_n = 50;
};

class MassDamperPlant final : public Plant {
 public:
  explicit MassDamperPlant(const MassDamperParams& p = MassDamperParams{}) : p_(p) {}
  void step(const Actuation& a, const double (&hand_force_n)[hal::kAxisCount], double dt_s) override;
  double position_m(std::size_t axis) const override { return x_m_[axis]; }
  double velocity_mps(std::size_t axis) const override { return v_mps_[axis]; }

 private:
  MassDamperParams p_;
  double x_m_[hal::kAxisCount] = {0, 0, 0};
  double v_mps_[hal::kAxisCount] = {0, 0, 0};
};

// The stage's sensors as one installation has them: encoders of
// counts_per_m (the count of the last line passed), and a 6-channel ADC
// whose channels 0-2 read the hand force at newtons_per_code plus a bias
// (so that tare has something to remove).
struct StageSensing {
  double counts_per_m = 1.0e6;     // = the sensing configuration's default
  double newtons_per_code = 1e-3;  // = the default calibration
  std::int32_t force_bias_codes = 37;
};
void sense(const Plant& plant, const double (&hand_force_n)[hal::kAxisCount], const StageSensing& s,
           MemoryEncoders& encoders, MemoryForceAdc& force);

}  // namespace vf::board::sim
