#include "vf/safety/motion_detector.hpp"

#include <cmath>

namespace vf::safety {

void MotionDetector::configure(const SafetyConfig& config, Real period_s) {
  config_ = config;
  period_s_ = period_s;
  following_limit_ticks_ = ticks_in(config.following_error_time_s, period_s, 1);
  jump_limit_m_ = config.max_joint_speed_mps * period_s + config.encoder_jump_margin_m;
  reset_history();
}

void MotionDetector::reset_history() {
  have_x_ = false;
  outside_ = false;
  following_ticks_ = 0;
}

void MotionDetector::check_sensed(const Vec3& x_m, const Vec3& v_mps, const Vec3& f_n, FaultLatch& latch) {
  const bool x_ok = is_computable(x_m);
  if (!(x_ok && is_computable(v_mps) && is_computable(f_n))) {
    // Which ones, each on record.
    const Vec3* vectors[3] = {&x_m, &v_mps, &f_n};
    const std::uint8_t sources[3] = {kWherePosition, kWhereVelocity, kWhereForce};
    for (std::size_t k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i) {
        const Real v = (*vectors[k])(i);
        if (!is_computable(v)) latch.detect(Fault::NonFinite, static_cast<std::uint8_t>(sources[k] | i), v);
      }
    }
  }
  if (!x_ok) {
    have_x_ = false;  // no position to hold or to compare with
    return;
  }
  if (have_x_) {
    const Real limit_m = jump_limit_m_;
    for (int i = 0; i < 3; ++i) {
      // |x - last| is x - last or last - x to the bit (round to nearest is
      // symmetric), both computable here.
      const Real step_m = std::fabs(x_m(i) - last_x_(i));
      if (step_m > limit_m) latch.detect(Fault::EncoderJump, static_cast<std::uint8_t>(i), step_m);
    }
  }
  last_x_ = x_m;
  have_x_ = true;
  const bool inside = in_box(x_m, config_.workspace_min_m, config_.workspace_max_m);
  if (!inside && !outside_) {
    // Latched on the way out; while outside, the command gate only lets the
    // tool move back in, so a clear outside the box is no deadlock.
    for (int i = 0; i < 3; ++i) {
      if (x_m(i) < config_.workspace_min_m(i) || x_m(i) > config_.workspace_max_m(i)) {
        latch.detect(Fault::WorkspaceExit, static_cast<std::uint8_t>(i), x_m(i));
        break;
      }
    }
  }
  outside_ = !inside;
}

void MotionDetector::check_servo(const Vec3& duty, const Vec3& x_d_m, const Vec3& x_m, FaultLatch& latch) {
  bool over = false;
  Real worst_m = 0;
  std::uint8_t worst_axis = 0;
  for (int i = 0; i < 3; ++i) {
    if (!is_computable(duty(i))) latch.detect(Fault::NonFinite, static_cast<std::uint8_t>(kWhereDuty | i), duty(i));
    const Real e = x_d_m(i) > x_m(i) ? x_d_m(i) - x_m(i) : x_m(i) - x_d_m(i);
    if (e > config_.following_error_limit_m) {
      over = true;
      if (e > worst_m) {
        worst_m = e;
        worst_axis = static_cast<std::uint8_t>(i);
      }
    }
  }
  following_ticks_ = over ? following_ticks_ + (following_ticks_ < following_limit_ticks_ ? 1U : 0U) : 0U;
  if (following_ticks_ >= following_limit_ticks_) latch.detect(Fault::FollowingError, worst_axis, worst_m);
}

}  // namespace vf::safety
