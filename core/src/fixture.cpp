#include "vf/fixture.hpp"

namespace vf {

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::Isotropic: return "isotropic";
    case Mode::Target: return "target";
    case Mode::Curve: return "curve";
    case Mode::Degenerate: return "degenerate";
  }
  return "unknown";
}

const char* fixture_kind_name(FixtureKind k) {
  switch (k) {
    case FixtureKind::None: return "none";
    case FixtureKind::Target: return "target";
    case FixtureKind::Curve: return "curve";
  }
  return "unknown";
}

Guidance target_guidance(const Vec3& x_t, const Vec3& x_a, Real c_tau) {
  Guidance g;
  g.delta = x_t - x_a;  // eq. (7)
  g.error = g.delta;
  g.c_tau = c_tau;
  g.mode = Mode::Target;
  return g;
}

Guidance curve_guidance(const ClosestPoint& cp, const Vec3& x_a, const Vec3& f, Real k_d,
                        Real c_tau) {
  Guidance g;
  g.c_tau = c_tau;
  g.mode = Mode::Curve;
  if (!cp.valid) {
    g.mode = Mode::Degenerate;
    return g;
  }
  g.error = cp.point - x_a;                                         // eq. (12)
  g.delta = signum(f.dot(cp.tangent)) * cp.tangent + k_d * g.error;  // eq. (13)
  return g;
}

FixtureOutput apply_admittance(const Guidance& g, const Admittance& a, const Scaling& s,
                               const Vec3& f) {
  FixtureOutput out;
  out.mode = g.mode;
  out.error = g.error;
  out.c_tau_eff = g.c_tau;
  const Admittance effective{a.c, g.c_tau};
  if (g.n == 2) {
    out.v_admittance = admittance_velocity(effective, projector(g.plane), f);
  } else {
    out.direction = unit_or_zero(g.delta);
    if (out.direction.isZero() && g.mode != Mode::Isotropic) out.mode = Mode::Degenerate;
    out.v_admittance = admittance_velocity_unit(effective, out.direction, f);
  }
  const ScaledVelocity sv = scale_velocity(s, out.v_admittance);
  out.v = sv.v;
  out.k_f = sv.k_f;
  out.clamped = sv.clamped;
  return out;
}

FixtureOutput VirtualFixture::step(const FixtureInput& in) {
  const Admittance& a = config_.admittance;
  Guidance g;
  ClosestPoint cp;
  switch (config_.kind) {
    case FixtureKind::None:
      g.c_tau = 1;
      g.mode = Mode::Isotropic;
      break;
    case FixtureKind::Target:
      g = target_guidance(config_.target, in.x_a, a.c_tau);
      break;
    case FixtureKind::Curve:
      if (path_ != nullptr && tracker_ != nullptr) cp = tracker_->update(*path_, in.x_a);
      g = curve_guidance(cp, in.x_a, in.f, config_.k_d, a.c_tau);
      break;
  }
  FixtureOutput out = apply_admittance(g, a, config_.scaling, in.f);
  out.s_hat_m = cp.s_m;
  out.segment = static_cast<std::uint32_t>(cp.segment);
  return out;
}

}  // namespace vf
