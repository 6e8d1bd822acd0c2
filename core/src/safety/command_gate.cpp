#include "vf/safety/command_gate.hpp"

namespace vf::safety {

void CommandGate::configure(const SafetyConfig& config, Real command_period_s) {
  config_ = config;
  command_period_s_ = command_period_s;
  reset_history();
}

void CommandGate::reset_history() {
  have_command_ = false;
  last_command_.setZero();
}

void CommandGate::at_rest() {
  last_command_.setZero();
  have_command_ = true;
}

Vec3 CommandGate::filter(const Vec3& v_mps, const Vec3& x_m, const Vec3& f_n, bool outside, FaultLatch& latch) {
  for (int i = 0; i < 3; ++i) {
    if (!is_computable(v_mps(i))) {
      latch.detect(Fault::NonFinite, static_cast<std::uint8_t>(kWhereCommand | i), v_mps(i));
      last_command_.setZero();
      return Vec3::Zero();
    }
  }
  const Vec3 previous = last_command_;
  const bool have_previous = have_command_;
  last_command_ = v_mps;
  have_command_ = true;
  const Real speed = v_mps.norm();
  if (speed > config_.max_velocity_mps) {
    latch.detect(Fault::VelocityLimit, 0xFF, speed);
    return Vec3::Zero();
  }
  if (have_previous) {
    const Real acceleration = (v_mps - previous).norm() / command_period_s_;
    if (acceleration > config_.max_acceleration_mps2) {
      latch.detect(Fault::AccelerationLimit, 0xFF, acceleration);
      return Vec3::Zero();
    }
  }
  return wall(v_mps, x_m, f_n, outside);
}

Vec3 CommandGate::wall_outside(const Vec3& v_mps, const Vec3& x_m, const Vec3& f_n) const {
  Vec3 v = v_mps;
  for (int i = 0; i < 3; ++i) {
    if (x_m(i) > config_.workspace_max_m(i) && v(i) > 0) v(i) = 0;
    if (x_m(i) < config_.workspace_min_m(i) && v(i) < 0) v(i) = 0;
  }
  // What is left of an anisotropic command can run against the push (the
  // part removed was the one along it): hold still instead.
  if (v.dot(f_n) < 0) return Vec3::Zero();
  return v;
}

Vec3 CommandGate::safe_command(Reaction r, const Vec3& f_n, Real c, Real v_max_mps) const {
  if (r != Reaction::IsotropicSlow || !is_computable(f_n) || !is_computable(c)) return Vec3::Zero();
  Vec3 v = c * f_n;
  const Real speed = v.norm();
  if (!is_computable(speed)) return Vec3::Zero();
  // The user's v_max holds in the safe mode too.
  const Real limit = v_max_mps < config_.slow_speed_mps ? v_max_mps : config_.slow_speed_mps;
  if (speed > limit) v *= limit / speed;
  return v;
}

}  // namespace vf::safety
