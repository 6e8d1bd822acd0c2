#pragma once
// Stage 3 of the tick: the fixture. VirtualFixture::step is the one place
// where guidance meets admittance (eqs. (6), (31)-(32)); this stage gives it
// the reference of stage 2 and owns the bumpless parameter ramp. It runs at
// the fixture rate (ControllerConfig::fixture_rate_divisor).
#include "vf/fixture.hpp"
#include "vf/runtime/reference_stage.hpp"

namespace vf::runtime {

class FixtureStage {
 public:
  FixtureStage(Path& path, ClosestPointTracker& tracker);

  // A new configuration; control_period_s becomes period_s, the fixture
  // stage's period (T of eq. (18)). The tracker searches afresh.
  void install(const FixtureConfig& config, Real period_s);
  // Back to the start (positioning disengaged, task at segment 0). The
  // tracker keeps what it knows (its answers do not depend on its history).
  // In place: a VirtualFixture temporary would put a whole FixtureConfig
  // (its task segments) on the tick's stack.
  void reset() { fixture_.restart(); }
  // Before running (while taring): the tracker acquires the closest point to
  // x_m, a tick's bounded work at a time, so that the first fixture tick has
  // an answer.
  void prime(const Vec3& x_m) { (void)tracker_.update(path_, x_m); }
  // One fixture tick (after advance_ramp): the fixture. A reference
  // from vision replaces the path tracker's p(s_hat) and delta_p; a stale
  // one gives v = 0 (Mode::Degenerate) and the command gate decides. Written
  // into `out` in place (every field).
  void run(const FixtureInput& in, const Reference& reference, FixtureOutput& out);
  // The same when the path tracker gives the reference (ReferenceStage::from_path()).
  void run(const FixtureInput& in, FixtureOutput& out) { fixture_.step(in, out); }
  // The ramp's next step, once per fixture tick, running or not.
  void advance_ramp();

  // What a parameter change starts from: the configuration with the ramp's
  // end values.
  FixtureConfig ramp_target() const;
  // Ramps admittance, scaling and k_d from where they are now to `target`
  // over `ticks` fixture ticks (at least 1).
  void ramp_to(const FixtureConfig& target, std::uint32_t ticks);
  // k_d can ramp while running only where rebuilding the fixture loses no
  // state: curve, tube and plane without fine positioning.
  bool k_d_live() const;

  const FixtureConfig& config() const { return fixture_.config(); }
  const VirtualFixture& fixture() const { return fixture_; }
  TaskConfig& task_storage() { return fixture_.task_storage(); }

 private:
  Path& path_;
  ClosestPointTracker& tracker_;
  VirtualFixture fixture_;
  // Admittance and scaling move linearly from ramp_from_ to ramp_to_ over
  // ramp_ticks_.
  Admittance ramp_from_a_, ramp_to_a_;
  Scaling ramp_from_s_, ramp_to_s_;
  Real ramp_from_k_d_ = 0, ramp_to_k_d_ = 0;
  std::uint32_t ramp_ticks_ = 0;
  std::uint32_t ramp_done_ = 0;
};

}  // namespace vf::runtime
