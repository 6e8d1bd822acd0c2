#include "vf/board/sim/stage.hpp"

namespace vf::board::sim {

SimStage::SimStage(const MassDamperParams& plant, const StageSensing& sensing) : plant_(plant), sensing_(sensing) {
  sense(plant_, hand_n_, sensing_, encoders, force);
}

void SimStage::set_hand_force_n(double fx, double fy, double fz) {
  hand_n_[0] = fx;
  hand_n_[1] = fy;
  hand_n_[2] = fz;
  sense(plant_, hand_n_, sensing_, encoders, force);
}

void SimStage::advance(double dt_s) {
  plant_.step(actuation(motors), hand_n_, dt_s);
  sense(plant_, hand_n_, sensing_, encoders, force);
}

}  // namespace vf::board::sim
