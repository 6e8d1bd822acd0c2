#include "vf/runtime/servo.hpp"

namespace vf::runtime {
namespace {

Real clamp(Real x, Real lo, Real hi) { return x < lo ? lo : (x > hi ? hi : x); }

}  // namespace

ConfigError check(const ServoConfig& c) {
  for (int axis = 0; axis < 3; ++axis) {
    if (!param_ok(ParamKey::ServoKp, c.gains.k_p(axis))) {
      return ConfigError::at("servo.k_p", param_info(ParamKey::ServoKp).problem, axis);
    }
    if (!param_ok(ParamKey::ServoKv, c.gains.k_v(axis))) {
      return ConfigError::at("servo.k_v", param_info(ParamKey::ServoKv).problem, axis);
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (!param_ok(ParamKey::NewtonsPerDuty, c.newtons_per_duty(axis))) return table_error(ParamKey::NewtonsPerDuty, axis);
  }
  if (!param_ok(ParamKey::DutyLimit, c.duty_limit)) return table_error(ParamKey::DutyLimit);
  if (!param_ok(ParamKey::MaxFollowingErrorM, c.max_following_error_m)) {
    return ConfigError::at("servo.max_following_error_m", param_info(ParamKey::MaxFollowingErrorM).problem);
  }
  return ConfigError::none();
}

ConfigError JointServo::configure(const ServoConfig& config, Real period_s) {
  const ConfigError e = check(config);
  if (!e.ok()) return e;
  config_ = config;
  period_s_ = period_s;
  duty_per_newton_ = config.newtons_per_duty.cwiseInverse();
  reset(last_x_);
  return e;
}

void JointServo::reset(const Vec3& x_m) {
  lead_.setZero();
  last_x_ = x_m;
  last_v_.setZero();
  last_v_d_.setZero();
  last_ = ServoOutput();
  last_.x_d_m = x_m;
}

const ServoOutput& JointServo::step(const Vec3& v_d_mps, const Vec3& x_m, const Vec3& v_mps) {
  step(v_d_mps, x_m, v_mps, last_);
  return last_;
}

void JointServo::step(const Vec3& v_d_mps, const Vec3& x_m, const Vec3& v_mps, ServoOutput& out) {
  // Computed in locals and written to `out` at the end: `out` may be any
  // record, so a store to it would make the compiler reload the gains.
  const Real limit = config_.duty_limit;
  const Real e_max = config_.max_following_error_m;
  const Real period_s = period_s_;
  Vec3 u_n;
  Vec3 duties;
  std::uint8_t held_axes = 0;
  std::uint8_t saturated_axes = 0;
  for (int i = 0; i < 3; ++i) {
    const Real k_p = config_.gains.k_p(i);
    const Real k_v = config_.gains.k_v(i);
    const Real v_d = v_d_mps(i);
    // The set-point stays where it was while the axis moved by dx...
    const Real held = clamp(lead_(i) - (x_m(i) - last_x_(i)), -e_max, e_max);
    // ...and advances by v_d T (eq. (16): x_d is the integral of v_d).
    Real lead = clamp(held + v_d * period_s, -e_max, e_max);
    Real u = k_p * lead + k_v * (v_d - v_mps(i));  // eq. (16)
    Real duty = u * duty_per_newton_(i);
    if (duty > limit || duty < -limit) {
      // Saturated: advancing the set-point further the way the duty already
      // saturates only winds up, so keep it where it was.
      const bool deeper = (duty > 0) == (lead > held);
      if (deeper && lead != held) {
        lead = held;
        u = k_p * lead + k_v * (v_d - v_mps(i));
        duty = u * duty_per_newton_(i);
        held_axes = static_cast<std::uint8_t>(held_axes | (1U << i));
        saturated_axes = static_cast<std::uint8_t>(saturated_axes | (1U << i));
      }
    }
    if (duty > limit || duty < -limit) {
      duty = duty > 0 ? limit : -limit;
      saturated_axes = static_cast<std::uint8_t>(saturated_axes | (1U << i));
    }
    lead_(i) = lead;
    u_n(i) = u;
    duties(i) = duty;
  }
  last_v_d_ = v_d_mps;
  out.v_d_mps = v_d_mps;
  out.x_d_m = x_m + lead_;
  out.u_n = u_n;
  out.duty = duties;
  out.saturated = saturated_axes;
  out.held = held_axes;
  last_x_ = x_m;
  last_v_ = v_mps;
}

ConfigError JointServo::set_gains(const ServoGains& gains) {
  ServoConfig next = config_;
  next.gains = gains;
  const ConfigError e = check(next);
  if (!e.ok()) return e;
  for (int i = 0; i < 3; ++i) {
    const Real held_u = config_.gains.k_p(i) * lead_(i) +
                        (config_.gains.k_v(i) - gains.k_v(i)) * (last_v_d_(i) - last_v_(i));
    lead_(i) = held_u / gains.k_p(i);
  }
  config_ = next;
  return e;
}

ConfigError JointServo::set_max_following_error(Real max_following_error_m) {
  ServoConfig next = config_;
  next.max_following_error_m = max_following_error_m;
  const ConfigError e = check(next);
  if (e.ok()) config_ = next;
  return e;
}

}  // namespace vf::runtime
