#pragma once
// The paper's stage as sim-board devices: the mass-damper plant with its
// encoders, force sensor and motor bridges as memory drivers. The built-in
// robot of the host firmware, of the on-target self-test and of the
// benchmarks. The sensors read the plant as it is: the hand force as soon as
// it is set, the position after each step.
#include "vf/board/sim/plant.hpp"

namespace vf::board::sim {

class SimStage {
 public:
  explicit SimStage(const MassDamperParams& plant = MassDamperParams{}, const StageSensing& sensing = StageSensing{});

  // The operator's hand on the handle, N (base frame).
  void set_hand_force_n(double fx, double fy, double fz);
  // One step of dt_s with what the motor driver holds.
  void advance(double dt_s);
  double position_m(std::size_t axis) const { return plant_.position_m(axis); }
  double velocity_mps(std::size_t axis) const { return plant_.velocity_mps(axis); }
  const StageSensing& sensing() const { return sensing_; }

  MemoryEncoders encoders;
  MemoryForceAdc force;
  MemoryMotorPwm motors;

 private:
  MassDamperPlant plant_;
  StageSensing sensing_;
  double hand_n_[hal::kAxisCount] = {0, 0, 0};
};

}  // namespace vf::board::sim
