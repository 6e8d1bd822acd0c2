#pragma once
// Stage 4 of the tick, the command gate: what of the fixture's velocity may
// be executed. It checks the command (non-finite, the velocity and
// acceleration limits), keeps it inside the workspace wall, and gives the
// command of a safe reaction (isotropic slow, or zero).
#include "vf/safety/fault_latch.hpp"

namespace vf::safety {

class CommandGate {
 public:
  // command_period_s: the period of the commands the gate sees (the
  // fixture stage's).
  void configure(const SafetyConfig& config, Real command_period_s);
  void reset_history();
  // Not driving: the next drive starts from rest.
  void at_rest();
  // The fixture's command: zero when a check failed, and at the workspace
  // boundary without its outward components. f_n is the force the fixture
  // was given: a wall-filtered command that would oppose it holds still
  // instead (docs/fuzzing.md, "Passivity").
  Vec3 filter(const Vec3& v_mps, const Vec3& x_m, const Vec3& f_n, bool outside, FaultLatch& latch);
  // Only the workspace wall, for a held command (the ticks between fixture
  // ticks). Inside the box (every servo tick's case) the command as it is.
  Vec3 wall(const Vec3& v_mps, const Vec3& x_m, const Vec3& f_n, bool outside) const {
    return outside ? wall_outside(v_mps, x_m, f_n) : v_mps;
  }
  // The command of a safe reaction: isotropic slow (v = c f, |v| at most
  // slow_speed_mps and the fixture's v_max_mps, whichever is lower) for
  // Reaction::IsotropicSlow, zero for anything else.
  Vec3 safe_command(Reaction r, const Vec3& f_n, Real c, Real v_max_mps) const;

 private:
  // The wall of a tool outside the box: no outward component, and no
  // command against the push.
  Vec3 wall_outside(const Vec3& v_mps, const Vec3& x_m, const Vec3& f_n) const;

  SafetyConfig config_;
  Real command_period_s_ = 0.001F;
  bool have_command_ = false;
  Vec3 last_command_ = Vec3::Zero();
};

}  // namespace vf::safety
