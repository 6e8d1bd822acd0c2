#pragma once
// Behaviour near a target (II-B2, III-A, III-E): the switching sphere S(rho),
// the four fine-positioning schemes inside it, the velocity reduction near
// the target and the reached-target tolerance.
//
// - Outside S the approach guidance (reference target, eq. (7), or a cone)
//   applies, with the maximum speed reduced linearly near the target:
//     v_lim(d) = floor + (v_max - floor) d / R   for d < R  (R = slow_radius)
//   (III-A: 0.1 mm/s within 10 mm). It needs a finite scaling.v_max.
// - On entering S the direction is frozen: delta = x_t - x_a at entry (the
//   reference-target direction, so the frozen line passes through x_t), and
//   the last commanded velocity is recorded as v_a.
//   free:         eq. (6) with the frozen delta and c_tau = 1;
//   hard:         eq. (6) with the frozen delta and c_tau = 0;
//   velocity:     eq. (17), v = k_c (x_t - x_a), whatever the force;
//   acceleration: eq. (18); a is integrated to a velocity at the control
//                 period: v <- v + a T, starting from v_a, so the command has
//                 no jump at the switch. R has rows (delta, tau, mu) with
//                 tau = (I - D) v_a and mu = delta x tau, normalised; when tau
//                 vanishes it is any unit vector orthogonal to delta
//                 (paper-notes, Resolved). v_r = (v_ref d_delta / rho, 0, 0),
//                 where d_delta is the distance to go along delta: the
//                 reference speed falls linearly from v_ref at the sphere to
//                 0 at the target, so the loop comes to rest on x_t (a
//                 constant v_r would settle past it).
//   The velocity reduction is off inside S for the two autonomous schemes
//   (III-E); v_max still clamps them. For free and hard it stays on inside S
//   unless slow_inside_sphere is false: then only v_max clamps them there
//   too. Table VI's hard time (0.72 s for the last 1 mm) cannot be had with
//   the reduction on (>= 2.4 s), so that experiment ran with it off
//   (docs/fixture-format.md, "The velocity reduction inside S").
// - For free, hard and velocity, the command at the switch is blended from the
//   last velocity before it over `smoothing_samples` ticks (II-B2): the k-th
//   tick after the switch uses v + (1 - k/(N+1)) (v_before - v). For free and
//   hard, a blend that would oppose the push (it reversed at the switch)
//   loses its component against the push (without_opposition).
// - The scheme stays engaged until the tool leaves S by kExitFactor (the free
//   scheme lets the user leave); then the approach applies again.
// - Within `tolerance_m` of x_t the target is reached: v = 0 from then on
//   (Mode::Reached) until reset().
// A zero sphere radius, slow radius and tolerance switch each part off; with
// all three zero the approach alone applies, unchanged.
#include "vf/fixture_types.hpp"

namespace vf {

enum class FineScheme : std::uint8_t { Free, Hard, Velocity, Acceleration };

const char* fine_scheme_name(FineScheme s);

struct PositioningConfig {
  Real sphere_radius_m = 0;          // rho of S(rho); 0: no switching sphere
  FineScheme scheme = FineScheme::Hard;
  Real k_c = 5;                      // 1/s, eq. (17)
  Vec3 k_v = Vec3(20, 40, 40);       // 1/s, diag K_v along (delta, tau, mu), eq. (18)
  Vec3 k_p = Vec3(25, 400, 400);     // 1/s^2, diag K_p along (delta, tau, mu)
  Real reference_speed_mps = 0;      // v_ref of eq. (18) at the sphere
  Real slow_radius_m = 0;            // R of the velocity reduction; 0: off
  Real slow_floor_mps = 0.0001F;     // the speed limit at the target
  bool slow_inside_sphere = true;    // free, hard: keep the reduction inside S
  Real tolerance_m = 0;              // reached-target tolerance; 0: never reached
  std::uint16_t smoothing_samples = 5;  // N of the switch blend; 0: off
};

// True when any part of the positioning behaviour is switched on.
bool positioning_enabled(const PositioningConfig& p);

// What the positioner needs from the fixture each tick.
struct PositioningTick {
  const PositioningConfig* config;
  Admittance admittance;
  Scaling scaling;
  Real period_s;            // control period T (eq. (18) integration)
  Vec3 target;              // x_t
  Vec3 v_previous;          // the command of the previous tick, m/s
  bool enter;               // the approach says: switch now (in S, or a cone tip)
  Real exit_radius_m;       // leave the scheme beyond this distance from x_t
};

class FinePositioner {
 public:
  static constexpr Real kExitFactor = 1.5F;
  // |tau| below this fraction of |v_a| counts as vanished (eq. (18)).
  static constexpr Real kTauNoise = 1e-4F;

  // One tick: `approach` is the guidance outside S.
  FixtureOutput step(const PositioningTick& tick, const Guidance& approach, const FixtureInput& in);
  void reset();
  bool engaged() const { return engaged_; }
  bool reached() const { return reached_; }

 private:
  void engage(const PositioningTick& tick, const FixtureInput& in);
  FixtureOutput autonomous(const PositioningTick& tick, const FixtureInput& in);

  bool engaged_ = false;
  bool reached_ = false;
  Vec3 frozen_delta_ = Vec3::Zero();  // unit
  Mat3 frame_ = Mat3::Identity();     // R of eq. (18): rows delta, tau, mu
  Vec3 v_entry_ = Vec3::Zero();       // v_a at entry
  Vec3 v_command_ = Vec3::Zero();     // integrated eq. (18) velocity
  Real entry_distance_m_ = 0;
  std::uint16_t smoothing_left_ = 0;
};

// v without its component against f (v itself when v . f >= 0): the
// nearest velocity that does not oppose the push.
Vec3 without_opposition(const Vec3& v, const Vec3& f);

// The speed limit of the velocity reduction at distance d from the target.
Real reduced_speed_limit(const PositioningConfig& p, Real v_max, Real distance_m);

}  // namespace vf
