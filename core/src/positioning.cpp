#include "vf/positioning.hpp"

#include "vf/plane.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace vf {

const char* fine_scheme_name(FineScheme s) {
  switch (s) {
    case FineScheme::Free: return "free";
    case FineScheme::Hard: return "hard";
    case FineScheme::Velocity: return "velocity";
    case FineScheme::Acceleration: return "acceleration";
  }
  return "unknown";
}

bool positioning_enabled(const PositioningConfig& p) {
  return p.sphere_radius_m > Real(0) || p.slow_radius_m > Real(0) || p.tolerance_m > Real(0);
}

Real reduced_speed_limit(const PositioningConfig& p, Real v_max, Real distance_m) {
  if (!(p.slow_radius_m > Real(0)) || !(distance_m < p.slow_radius_m) || !is_finite(v_max))
    return v_max;
  const Real floor = p.slow_floor_mps < v_max ? p.slow_floor_mps : v_max;
  // III-A: the maximum speed falls linearly to the floor at the target.
  return floor + (v_max - floor) * (distance_m / p.slow_radius_m);
}

Vec3 without_opposition(const Vec3& v, const Vec3& f) {
  const Real against = v.dot(f);
  if (!(against < Real(0))) return v;
  // The nearest velocity with v . f = 0: the part of v orthogonal to f.
  const Vec3 u = unit_or_zero(f);
  return v - u * u.dot(v);
}

void FinePositioner::reset() { *this = FinePositioner(); }

void FinePositioner::engage(const PositioningTick& tick, const FixtureInput& in) {
  engaged_ = true;
  const Vec3 delta_t = tick.target - in.x_a;
  frozen_delta_ = unit_or_zero(delta_t);
  if (frozen_delta_.isZero()) frozen_delta_ = Vec3(1, 0, 0);  // on the target: any line
  entry_distance_m_ = std::sqrt(delta_t.squaredNorm());
  v_entry_ = is_finite(tick.v_previous) ? tick.v_previous : Vec3(Vec3::Zero());
  v_command_ = v_entry_;
  smoothing_left_ = tick.config->smoothing_samples;
  // Eq. (18): R has the unit vectors of (delta, tau, mu) as rows.
  const Vec3 tau = v_entry_ - frozen_delta_ * frozen_delta_.dot(v_entry_);  // (I - D) v_a
  // A tau that is rounding noise of an entry along delta has no direction
  // (and normalising it would give a vector far from orthogonal to delta).
  const Real noise = kTauNoise * std::sqrt(v_entry_.squaredNorm());
  Vec3 tau_unit = tau.squaredNorm() > noise * noise ? unit_or_zero(tau) : Vec3(Vec3::Zero());
  // paper-notes, Resolved: entry along delta leaves tau = 0; any unit vector
  // orthogonal to delta completes the frame.
  if (tau_unit.isZero()) tau_unit = any_orthogonal_unit(frozen_delta_);
  // One more Gram-Schmidt pass keeps R orthonormal to rounding, so R^-1 = R'.
  tau_unit = unit_or_zero(tau_unit - frozen_delta_ * frozen_delta_.dot(tau_unit));
  const Vec3 mu = frozen_delta_.cross(tau_unit);
  frame_.row(0) = frozen_delta_.transpose();
  frame_.row(1) = tau_unit.transpose();
  frame_.row(2) = mu.transpose();
}

FixtureOutput FinePositioner::autonomous(const PositioningTick& tick, const FixtureInput& in) {
  const PositioningConfig& p = *tick.config;
  const Vec3 delta_t = tick.target - in.x_a;
  FixtureOutput out;
  out.error = delta_t;
  out.direction = frozen_delta_;
  out.c_tau_eff = 0;
  Vec3 v;
  if (p.scheme == FineScheme::Velocity) {
    out.mode = Mode::SnapVelocity;
    v = p.k_c * delta_t;  // eq. (17)
  } else {
    out.mode = Mode::SnapAcceleration;
    const Vec3 to_go = frame_ * delta_t;  // R (x_t - x_a)
    Real profile = entry_distance_m_ > Real(0) ? to_go.x() / entry_distance_m_ : Real(0);
    if (profile > Real(1)) profile = 1;
    if (profile < Real(-1)) profile = -1;
    const Vec3 v_r(p.reference_speed_mps * profile, 0, 0);
    const Vec3 a_frame = p.k_v.cwiseProduct(v_r - frame_ * v_command_) + p.k_p.cwiseProduct(to_go);
    const Vec3 a = frame_.transpose() * a_frame;  // R^-1 = R'
    v = v_command_ + a * tick.period_s;
  }
  // No velocity reduction inside S for the autonomous schemes (III-E); the
  // v_max clamp still holds.
  Scaling clamp_only;
  clamp_only.v_max = tick.scaling.v_max;
  const ScaledVelocity sv = scale_velocity(clamp_only, v);
  out.v_admittance = v;
  out.v = sv.v;
  out.clamped = sv.clamped;
  if (p.scheme == FineScheme::Acceleration) v_command_ = sv.v;  // no wind-up past v_max
  return out;
}

FixtureOutput FinePositioner::step(const PositioningTick& tick, const Guidance& approach,
                                   const FixtureInput& in) {
  const PositioningConfig& p = *tick.config;
  const Vec3 delta_t = tick.target - in.x_a;
  const Real distance = std::sqrt(delta_t.squaredNorm());
  if (!reached_ && p.tolerance_m > Real(0) && distance <= p.tolerance_m) reached_ = true;
  if (reached_) {
    FixtureOutput out;
    out.mode = Mode::Reached;
    out.reached = true;
    out.error = delta_t;
    out.c_tau_eff = 0;
    return out;
  }
  if (engaged_ && distance > tick.exit_radius_m) engaged_ = false;
  if (!engaged_ && tick.enter) engage(tick, in);

  Scaling slowed = tick.scaling;
  slowed.v_max = reduced_speed_limit(p, tick.scaling.v_max, distance);
  if (!engaged_) return apply_admittance(approach, tick.admittance, slowed, in.f);

  FixtureOutput out;
  if (p.scheme == FineScheme::Free || p.scheme == FineScheme::Hard) {
    Guidance g;
    g.delta = frozen_delta_;
    g.error = delta_t;
    g.c_tau = p.scheme == FineScheme::Free ? Real(1) : Real(0);
    g.mode = p.scheme == FineScheme::Free ? Mode::FineFree : Mode::FineHard;
    out = apply_admittance(g, tick.admittance, p.slow_inside_sphere ? slowed : tick.scaling, in.f);
  } else {
    out = autonomous(tick, in);
  }
  if (p.scheme != FineScheme::Acceleration && smoothing_left_ > 0) {
    // II-B2: a time-weighted blend from the velocity before the switch.
    const Real w = Real(smoothing_left_) / Real(p.smoothing_samples + 1);
    out.v = out.v + w * (v_entry_ - out.v);
    --smoothing_left_;
    // The velocity before the switch answered the previous push; for free
    // and hard (the user's schemes) the blend may not oppose this one.
    if (p.scheme != FineScheme::Velocity) out.v = without_opposition(out.v, in.f);
  }
  return out;
}

}  // namespace vf
