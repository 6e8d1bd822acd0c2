#include "vf/runtime/fixture_stage.hpp"

namespace vf::runtime {
namespace {

// Linear interpolation that does not produce NaN from an infinite end: a
// ramp to or from infinity jumps to the new value.
Real ramp_value(Real from, Real to, Real w) {
  if (!is_finite(from) || !is_finite(to)) return to;
  return from + (to - from) * w;
}

}  // namespace

FixtureStage::FixtureStage(Path& path, ClosestPointTracker& tracker)
    : path_(path), tracker_(tracker), fixture_(FixtureConfig(), &path, &tracker) {}

void FixtureStage::install(const FixtureConfig& config, Real period_s) {
  FixtureConfig c = config;
  c.control_period_s = period_s;
  fixture_ = VirtualFixture(c, &path_, &tracker_);
  tracker_.reset();
  ramp_to_a_ = ramp_from_a_ = c.admittance;
  ramp_to_s_ = ramp_from_s_ = c.scaling;
  ramp_to_k_d_ = ramp_from_k_d_ = c.k_d;
  ramp_ticks_ = ramp_done_ = 0;
}

void FixtureStage::run(const FixtureInput& in, const Reference& reference, FixtureOutput& out) {
  if (reference.stale) {
    out = FixtureOutput();
    out.mode = Mode::Degenerate;  // no current reference: the command gate holds or goes slow
    return;
  }
  if (!reference.from_vision) {
    fixture_.step(in, out);
    return;
  }
  FixtureInput with_reference = in;
  with_reference.reference = &reference.measured;
  with_reference.reference_curvature_per_m = reference.curvature_per_m;
  fixture_.step(with_reference, out);
}

void FixtureStage::advance_ramp() {
  if (ramp_done_ >= ramp_ticks_) return;
  ++ramp_done_;
  const Real w = static_cast<Real>(ramp_done_) / static_cast<Real>(ramp_ticks_);
  Admittance a;
  a.c = ramp_value(ramp_from_a_.c, ramp_to_a_.c, w);
  a.c_tau = ramp_value(ramp_from_a_.c_tau, ramp_to_a_.c_tau, w);
  Scaling s;
  s.s1 = ramp_value(ramp_from_s_.s1, ramp_to_s_.s1, w);
  s.s2 = ramp_value(ramp_from_s_.s2, ramp_to_s_.s2, w);
  s.kappa = ramp_value(ramp_from_s_.kappa, ramp_to_s_.kappa, w);
  s.v_max = ramp_value(ramp_from_s_.v_max, ramp_to_s_.v_max, w);
  const Real k_d = ramp_value(ramp_from_k_d_, ramp_to_k_d_, w);
  fixture_.set_admittance(a);
  fixture_.set_scaling(s);
  // A new k_d restarts the law in place, keeping the tracker (k_d_live()
  // said the fixture holds no other state).
  if (k_d != fixture_.config().k_d) fixture_.restart(k_d);
}

FixtureConfig FixtureStage::ramp_target() const {
  FixtureConfig target = fixture_.config();
  target.admittance = ramp_to_a_;
  target.scaling = ramp_to_s_;
  return target;
}

void FixtureStage::ramp_to(const FixtureConfig& target, std::uint32_t ticks) {
  ramp_from_a_ = fixture_.config().admittance;
  ramp_from_s_ = fixture_.config().scaling;
  ramp_from_k_d_ = fixture_.config().k_d;
  ramp_to_a_ = target.admittance;
  ramp_to_s_ = target.scaling;
  ramp_to_k_d_ = target.k_d;
  ramp_ticks_ = ticks < 1 ? 1 : ticks;
  ramp_done_ = 0;
}

bool FixtureStage::k_d_live() const {
  const FixtureConfig& c = fixture_.config();
  const bool stateless_kind =
      c.kind == FixtureKind::Curve || c.kind == FixtureKind::Tube || c.kind == FixtureKind::Plane;
  return stateless_kind && !positioning_enabled(c.positioning);
}

}  // namespace vf::runtime
