#pragma once
// The motion detector: what the sensed state and the servo say about the
// tool's motion. Non-finite position, velocity or force; an encoder jump
// (more motion in one tick than the stage can make); the tool leaving the
// workspace box; non-finite duty; the servo's following error.
#include "vf/safety/fault_latch.hpp"

namespace vf::safety {

class MotionDetector {
 public:
  // period_s: the tick's (the servo's).
  void configure(const SafetyConfig& config, Real period_s);
  void reset_history();
  // Not driving: the next drive starts without following history.
  void at_rest() { following_ticks_ = 0; }
  void check_sensed(const Vec3& x_m, const Vec3& v_mps, const Vec3& f_n, FaultLatch& latch);
  void check_servo(const Vec3& duty, const Vec3& x_d_m, const Vec3& x_m, FaultLatch& latch);
  // The tool is outside the workspace box (as of the last check_sensed).
  bool outside() const { return outside_; }

 private:
  SafetyConfig config_;
  Real period_s_ = 0.001F;
  bool have_x_ = false;
  Vec3 last_x_ = Vec3::Zero();
  bool outside_ = false;
  std::uint32_t following_ticks_ = 0;
  std::uint32_t following_limit_ticks_ = 1;
  Real jump_limit_m_ = 0;  // max_joint_speed_mps T + encoder_jump_margin_m, set by configure()
};

}  // namespace vf::safety
