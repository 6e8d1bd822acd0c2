#include "vfsim/world/human_operator.hpp"

#include <algorithm>
#include <cmath>

namespace vfsim::world {

namespace {
constexpr double kTwoPi = 6.283185307179586;
// Time base of the person's estimate of the tool's velocity, s.
constexpr double kVelocityBase_s = 0.04;
// How often the person re-judges the turn ahead, s.
constexpr double kPlanPeriod_s = 0.01;
// How fast the person, holding still, learns to cancel the tool's own drift, s.
constexpr double kHoldTime_s = 0.5;
// Within this of a target the person stops probing walls and aims at it, m.
constexpr double kProbeFade_m = 0.010;
}  // namespace

double LearnedGain::speed_for_force(double f_N) const {
  const double u = c * std::fabs(f_N);
  const double k_f = u <= kappa ? s1 : s1 * (1.0 + s2 * (u - kappa));  // eq. (31)
  return std::min(k_f * u, v_max);
}

double LearnedGain::force_for_speed(double v) const {
  if (!(v > 0)) return 0;
  const double v_want = std::min(v, v_max);
  double u = v_want / s1;
  if (u > kappa && s2 > 0) {
    // v = s1 s2 u^2 + s1 (1 - s2 kappa) u on the ramp of eq. (31).
    const double a = s1 * s2;
    const double b = s1 * (1.0 - s2 * kappa);
    u = (-b + std::sqrt(b * b + 4.0 * a * v_want)) / (2.0 * a);
  }
  double f = u / c;
  // Wanting to go at the limit, people push a little past it.
  if (v >= v_max) f *= 1.1;
  return f;
}

double LearnedGain::lateral_admittance(double f_N) const {
  const double u = c * std::fabs(f_N);
  const double k_f = u <= kappa ? s1 : s1 * (1.0 + s2 * (u - kappa));
  if (k_f * u >= v_max && u > 0) return v_max / std::fabs(f_N);  // the clamp scales sideways pushes too
  return k_f * c;
}

HumanOperator::HumanOperator(const OperatorParams& mean, const LearnedGain& gain, Curve route,
                             RouteEnd end, double tick_s, std::uint64_t subject_seed,
                             std::uint64_t trial_seed)
    : p_(mean), gain_(gain), route_(std::move(route)), end_(end), tick_s_(tick_s), rng_(mix64(trial_seed ^ 0x5EED)) {
  // Subject-to-subject and trial-to-trial spread, one draw per statement so
  // the order is fixed.
  Random subject(subject_seed);
  Random trial(trial_seed);
  auto vary = [&](double& x) {
    const double a = subject.spread(mean.subject_cv);
    const double b = trial.spread(mean.trial_cv);
    x *= a * b;
  };
  vary(p_.preferred_speed_m_per_s);
  vary(p_.reaction_delay_s);
  vary(p_.anticipation);
  vary(p_.power_law_gain);
  vary(p_.comfort_error_m);
  vary(p_.correction_rate_per_s);
  vary(p_.correction_damping_s);
  vary(p_.correction_integral_per_s);
  vary(p_.tremor_rms_N);
  vary(p_.tremor_frequency_hz);
  vary(p_.drift_rms_N);
  vary(p_.drift_time_constant_s);
  p_.anticipation = std::clamp(p_.anticipation, 0.0, 1.0);
  p_.tremor_frequency_hz = std::clamp(p_.tremor_frequency_hz, 8.0, 12.0);  // the physiological band

  const auto n = static_cast<std::size_t>(std::ceil((p_.reaction_delay_s + 2 * kVelocityBase_s) / tick_s_)) + 4;
  history_.assign(n, Vec2d::Zero());
  const double w = kTwoPi * p_.tremor_frequency_hz;
  const double zeta = p_.tremor_bandwidth_hz / (2.0 * p_.tremor_frequency_hz);
  // Stationary variance of x'' + 2 zeta w x' + w^2 x = g * white is g^2 / (4 zeta w^3).
  tremor_input_gain_ = p_.tremor_rms_N * std::sqrt(4.0 * zeta * w * w * w);
  tremor_drive_scale_ = tremor_input_gain_ / std::sqrt(tick_s_);
  tremor_damping_ = 2.0 * zeta * w;
  tremor_stiffness_ = w * w;
  probe_phase_ = rng_.uniform(0.0, kTwoPi);
}

Vec2d HumanOperator::seen(double delay_s) const {
  if (count_ == 0) return Vec2d::Zero();
  auto back = static_cast<std::size_t>(std::lround(delay_s / tick_s_));
  back = std::min(back, count_ - 1);
  return history_[(head_ + history_.size() - 1 - back) % history_.size()];
}

Vec3d HumanOperator::force(double t_s, const Vec3d& tool_tip_m) {
  history_[head_] = tool_tip_m.head<2>();
  head_ = (head_ + 1) % history_.size();
  count_ = std::min(count_ + 1, history_.size());
  if (route_.empty()) return Vec3d::Zero();

  const double delay = p_.reaction_delay_s;
  const Vec2d tip_seen = seen(delay);
  const Vec2d v_seen = (tip_seen - seen(delay + kVelocityBase_s)) / kVelocityBase_s;
  const CurvePoint cp = have_hint_ ? route_.closest_near(tip_seen, hint_) : route_.closest(tip_seen);
  hint_ = cp.segment;
  have_hint_ = true;

  // Aiming at the mark (set_fixture_finishing), the route is the line from
  // where the tool was seen when the fixture switched to the mark.
  const Vec2d mark = route_.point_at(route_.length_m());
  const Vec2d to_mark = mark - tip_seen;
  if (aim_at_mark_ && !have_aim_origin_) {
    aim_origin_ = tip_seen;
    have_aim_origin_ = true;
  }
  const bool aiming = aim_at_mark_ && end_ == RouteEnd::Stop && (mark - aim_origin_).norm() > 0;
  const Vec2d aim_dir = aiming ? Vec2d((mark - aim_origin_).normalized()) : Vec2d::Zero();
  // The nearest point of the line (the mark itself once past it).
  const double aim_length = (mark - aim_origin_).norm();
  const Vec2d route_point =
      aiming ? Vec2d(aim_origin_ + std::clamp((tip_seen - aim_origin_).dot(aim_dir), 0.0, aim_length) * aim_dir)
             : cp.point;

  // Predict part of the delay: progress along the route and sideways motion.
  const Vec2d t_here = aiming ? aim_dir : cp.tangent;
  const double along_speed = v_seen.dot(t_here);
  const Vec2d lateral_v = v_seen - along_speed * t_here;
  const double lead = p_.anticipation * delay;
  const double s_pred = cp.s_m + lead * std::max(along_speed, 0.0);
  const Vec2d e_pred = (route_point - tip_seen) - lead * lateral_v;

  // Speed wanted: preferred, limited in turns (two-thirds power law, v = K R^(1/3)),
  // and lowered when the error looks large.
  // The turn ahead is re-judged every kPlanPeriod_s, not every tick.
  if (t_s >= next_plan_s_) {
    const double look_m = std::max(0.2 * p_.preferred_speed_m_per_s, 1e-6);
    const double kappa = route_.curvature_at(s_pred, look_m);
    turn_speed_limit_ = kappa > 0 ? p_.power_law_gain * std::cbrt(1.0 / kappa) : 1e9;
    next_plan_s_ = t_s + kPlanPeriod_s;
  }
  double v_star = std::min(p_.preferred_speed_m_per_s, turn_speed_limit_);
  const double e_rel = e_pred.norm() / p_.comfort_error_m;
  v_star /= 1.0 + e_rel * e_rel;

  // The velocity the person wants: along the route, plus a correction of
  // the (predicted) error like a PD with a slow integral. People learn the
  // robot's force-to-speed law in practice, so they turn this velocity into
  // a push through its inverse (LearnedGain), whatever the scaling law.
  Vec2d along_dir = aiming ? t_here : route_.tangent_at(s_pred);
  double along_speed_wanted = v_star;
  double probe_scale = 1.0;
  bool heading_for_mark = false;
  if (end_ == RouteEnd::Stop) {
    // Finishing, people stop leaning on walls, and when pushing through they
    // push toward the mark (back again if they passed it) once they aim at
    // it, or once the route to it runs straight there (no longer than the
    // line to it, to within their comfort error): not across the gap of a
    // hairpin whose other leg passes near the mark.
    probe_scale = std::min(1.0, to_mark.norm() / kProbeFade_m);
    const bool route_straight = route_.length_m() - cp.s_m <= to_mark.norm() + p_.comfort_error_m;
    heading_for_mark = aiming || route_straight;
    if (p_.push_through && heading_for_mark && to_mark.norm() < kProbeFade_m && to_mark.norm() > 0)
      along_dir = to_mark.normalized();
    const Vec2d end_point = route_.point_at(route_.length_m());
    const Vec2d end_tangent = route_.tangent_at(route_.length_m());
    const double remaining = aiming ? to_mark.dot(aim_dir) - lead * along_speed
                             : cp.s_m >= route_.length_m() - 1e-9
                                 ? (end_point - tip_seen).dot(end_tangent) - lead * v_seen.dot(end_tangent)
                                 : route_.length_m() - s_pred;
    along_speed_wanted = p_.push_through ? v_star
                                         : std::copysign(std::min(v_star, std::fabs(remaining) / p_.approach_time_s), remaining);
  }
  const double dt = tick_s_;
  const double rate = p_.correction_rate_per_s;
  integral_v_ += rate * p_.correction_integral_per_s * e_pred * dt;
  const double i_max = 0.6 * gain_.v_max;
  if (integral_v_.norm() > i_max) integral_v_ *= i_max / integral_v_.norm();
  // The D part acts on the seen sideways velocity (a derivative of the seen
  // error): differentiating the predicted error would feed the robot's own
  // instant response back through the delay.
  const Vec2d v_wanted = along_speed_wanted * along_dir +
                         rate * (e_pred - p_.correction_damping_s * lateral_v) + integral_v_;
  const double speed_wanted = v_wanted.norm();
  Vec2d f = Vec2d::Zero();
  if (speed_wanted > 0) f = gain_.force_for_speed(speed_wanted) * (v_wanted / speed_wanted);
  if (end_ == RouteEnd::Stop && !p_.push_through) {
    const Vec2d to_end = route_.point_at(route_.length_m()) - tip_seen;
    const bool within_resolution = to_end.norm() < p_.visual_resolution_m;
    // Heading for the mark, the push wanted is gentler than the person can
    // push: a steady push at the floor, corrected through the reaction
    // delay, would swing about the mark by the floor speed times the delay.
    // People then move in discrete submovements instead (Meyer et al. 1988):
    // a push toward where the mark seems to be, sized to the distance seen,
    // and a pause long enough to see where it ended before the next.
    const bool below_floor = f.norm() < p_.min_push_N;
    if (within_resolution || (below_floor && heading_for_mark)) {
      integral_v_.setZero();
      if (t_s >= next_pulse_s_) {
        // Toward where the mark seems to be, judged to within the resolution.
        const Vec2d judged(to_end.x() + p_.visual_resolution_m * rng_.gaussian(),
                           to_end.y() + p_.visual_resolution_m * rng_.gaussian());
        pulse_dir_ = judged.norm() > 0 ? Vec2d(judged.normalized()) : along_dir;
        // On the mark as far as the eye can tell, the distance is unknown and
        // the person searches in pulses of a set length; otherwise the pulse
        // lasts what the floor push needs to cover the distance judged.
        const double floor_speed = gain_.speed_for_force(p_.min_push_N);
        pulse_length_s_ = within_resolution || !(floor_speed > 0)
                              ? p_.search_pulse_s
                              : judged.norm() / floor_speed;
        pulse_start_s_ = t_s;
        next_pulse_s_ = t_s + std::max(p_.search_period_s, pulse_length_s_ + p_.reaction_delay_s);
      }
      const bool pushing = t_s < pulse_start_s_ + pulse_length_s_;
      // Holding still between pushes, the person leans against what the
      // tool is seen to do by itself (a force sensor's drifting bias moves
      // an admittance-controlled tool): once the pause is seen, the hold
      // integrates the seen velocity back to zero within kHoldTime_s.
      const bool pause_seen = t_s >= pulse_start_s_ + pulse_length_s_ + delay + kVelocityBase_s;
      const double admittance = gain_.lateral_admittance(0.0);
      if (!pushing && pause_seen && admittance > 0) hold_N_ -= (dt / kHoldTime_s) * v_seen / admittance;
      if (hold_N_.norm() > p_.min_push_N) hold_N_ *= p_.min_push_N / hold_N_.norm();
      f = (pushing ? Vec2d(p_.min_push_N * pulse_dir_) : Vec2d::Zero()) + hold_N_;
    } else if (below_floor && f.norm() > 0) {
      f *= p_.min_push_N / f.norm();
    }
  }

  // Tremor (band-pass resonator) and drift (Ornstein-Uhlenbeck), per axis.
  for (int i = 0; i < 2; ++i) {
    const double drive = tremor_drive_scale_ * rng_.gaussian();
    tremor_v_(i) += dt * (drive - tremor_damping_ * tremor_v_(i) - tremor_stiffness_ * tremor_x_(i));
    tremor_x_(i) += dt * tremor_v_(i);
  }
  // The drift is seconds slow: stepped every kPlanPeriod_s (exact
  // Ornstein-Uhlenbeck update for that step).
  drift_elapsed_s_ += dt;
  if (drift_elapsed_s_ >= kPlanPeriod_s) {
    const double decay = std::exp(-drift_elapsed_s_ / p_.drift_time_constant_s);
    const double sd = p_.drift_rms_N * std::sqrt(1.0 - decay * decay);
    for (int i = 0; i < 2; ++i) {
      const double z = rng_.gaussian();
      drift_N_(i) = decay * drift_N_(i) + sd * z;
    }
    drift_elapsed_s_ = 0;
  }
  // Signal-dependent noise (Harris & Wolpert 1998): tremor and drift grow
  // with the force the person exerts; rms values are given at the reference.
  const double noise_scale = (f.norm() + p_.noise_floor_N) / (p_.noise_reference_force_N + p_.noise_floor_N);
  f += noise_scale * (tremor_x_ + drift_N_);
  if (p_.probe_force_N > 0) {
    const Vec2d normal(-along_dir.y(), along_dir.x());
    f += probe_scale * p_.probe_force_N * std::sin(kTwoPi * t_s / p_.probe_period_s + probe_phase_) * normal;
  }
  if (f.norm() > p_.max_force_N) f *= p_.max_force_N / f.norm();
  return {f.x(), f.y(), 0.0};
}

void HumanOperator::set_fixture_finishing(bool finishing) {
  if (!finishing) have_aim_origin_ = false;
  aim_at_mark_ = finishing;
}

Vec3d AutonomousDriver::force(const Vec2d& tangent_base, bool have_measurement) const {
  if (!have_measurement) return Vec3d::Zero();
  const Vec2d f = force_N_ * tangent_base;
  return {f.x(), f.y(), 0.0};
}

}  // namespace vfsim::world
