#pragma once
// One control tick of the fixture math: state in, command out.
//   FixtureOutput out = fixture.step({x_a, f});
// applies the fixture's guidance, the admittance law (6) and the velocity
// scaling (31)-(32).
#include "vf/admittance.hpp"
#include "vf/guidance.hpp"
#include "vf/scaling.hpp"

namespace vf {

enum class FixtureKind : std::uint8_t { None, Target, Curve };

const char* fixture_kind_name(FixtureKind k);

struct FixtureInput {
  Vec3 x_a = Vec3::Zero();  // tool tip position, base frame, m
  Vec3 f = Vec3::Zero();    // handle force, base frame, N
};

struct FixtureOutput {
  Vec3 v = Vec3::Zero();            // commanded velocity, m/s (after scaling)
  Vec3 v_admittance = Vec3::Zero(); // eq. (6) before scaling, m/s
  Vec3 direction = Vec3::Zero();    // unit preferred direction (n = 1), or zero
  Real c_tau_eff = 1;
  Vec3 error = Vec3::Zero();        // e, m
  Real k_f = 1;
  bool clamped = false;             // v_max was hit (or a non-finite result zeroed)
  Mode mode = Mode::Isotropic;
  Real s_hat_m = 0;                 // curve fixtures: arc length of the closest point
  std::uint32_t segment = 0;
};

struct FixtureConfig {
  FixtureKind kind = FixtureKind::None;
  Admittance admittance;
  Scaling scaling;
  Vec3 target = Vec3::Zero();  // x_t, m
  Real k_d = 0;                // 1/m
};

// Eq. (6) then (31)-(32) applied to a guidance.
FixtureOutput apply_admittance(const Guidance& g, const Admittance& a, const Scaling& s,
                               const Vec3& f);

// A fixture and its state (the closest-point tracker). The path and tracker
// are owned by the caller; the fixture holds no heap and no globals.
class VirtualFixture {
 public:
  VirtualFixture(const FixtureConfig& config, const Path* path, ClosestPointTracker* tracker)
      : config_(config), path_(path), tracker_(tracker) {}

  FixtureOutput step(const FixtureInput& in);

  const FixtureConfig& config() const { return config_; }
  // Parameters take effect on the next tick; the law is memoryless in them,
  // so the change is bumpless up to the change of the law itself.
  void set_admittance(const Admittance& a) { config_.admittance = a; }
  void set_scaling(const Scaling& s) { config_.scaling = s; }

 private:
  FixtureConfig config_;
  const Path* path_;
  ClosestPointTracker* tracker_;
};

}  // namespace vf
