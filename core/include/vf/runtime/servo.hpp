#pragma once
// The joint servo of eq. (16): per axis, a PD on the set-point x_d, which is
// integrated from the fixture's velocity v_d, with velocity feed-forward:
//   u = k_p (x_d - x) + k_v (v_d - x'),   x_d = integral of v_d,
// then u becomes a PWM duty (duty = u / newtons_per_duty), clamped to the
// duty limit. Anti-windup: on an axis whose duty saturates, x_d does not
// advance in the direction that deepens the saturation, and |x_d - x| never
// exceeds max_following_error_m.
//
// Numerics: the servo keeps the lead x_d - x, not x_d itself. A float
// position of 0.1 m has a spacing of 7.5 nm, while v_d T at 0.1 mm/s and
// 10 kHz is 10 nm: integrating an absolute x_d would lose most of each
// step. The lead is small, so it keeps them:
//   lead_k = lead_{k-1} + v_d T - (x_k - x_{k-1}).
#include "vf/config_error.hpp"
#include "vf/types.hpp"

namespace vf::runtime {

struct ServoGains {
  Vec3 k_p = Vec3::Constant(2000.0F);  // N/m
  Vec3 k_v = Vec3::Constant(40.0F);    // N s/m
};

struct ServoConfig {
  ServoGains gains;
  Vec3 newtons_per_duty = Vec3::Constant(20.0F);  // motor force at duty 1, N
  Real duty_limit = 1;                            // (0, 1]
  Real max_following_error_m = 0.002F;
};

ConfigError check(const ServoConfig& c);

struct ServoOutput {
  Vec3 x_d_m = Vec3::Zero();   // set-point
  Vec3 v_d_mps = Vec3::Zero(); // the fixture's velocity (feed-forward)
  Vec3 u_n = Vec3::Zero();     // PD output before saturation, N
  Vec3 duty = Vec3::Zero();    // clamped to [-duty_limit, duty_limit]
  std::uint8_t saturated = 0;  // bit i: axis i at its duty limit (or held just below it)
  std::uint8_t held = 0;       // bit i: anti-windup held x_d on axis i
};

class JointServo {
 public:
  ConfigError configure(const ServoConfig& config, Real period_s);
  // x_d = x and no memory: the next step starts without a bump. last() is
  // then the output at rest (x_d = x, the rest 0).
  void reset(const Vec3& x_m);
  // The output is last(), written in place.
  const ServoOutput& step(const Vec3& v_d_mps, const Vec3& x_m, const Vec3& v_mps);
  // The same, written into `out` (every field) instead of last(): the
  // controller's record of the tick holds the only copy.
  void step(const Vec3& v_d_mps, const Vec3& x_m, const Vec3& v_mps, ServoOutput& out);
  // Changes k_p and k_v without a bump in u: x_d is re-seeded so that the
  // last step's u is unchanged under the new gains,
  //   x_d' - x = (k_p (x_d - x) + (k_v - k_v') (v_d - v)) / k_p'.
  ConfigError set_gains(const ServoGains& gains);
  ConfigError set_max_following_error(Real max_following_error_m);
  const ServoConfig& config() const { return config_; }
  // The output of the last reset() or three-argument step().
  const ServoOutput& last() const { return last_; }

 private:
  ServoConfig config_;
  Real period_s_ = 0.001F;
  Vec3 duty_per_newton_ = Vec3::Constant(0.05F);
  Vec3 lead_ = Vec3::Zero();   // x_d - x at last_x_
  Vec3 last_x_ = Vec3::Zero();
  Vec3 last_v_ = Vec3::Zero();
  Vec3 last_v_d_ = Vec3::Zero();  // the last step's v_d (set_gains keeps its u)
  ServoOutput last_;
};

}  // namespace vf::runtime
