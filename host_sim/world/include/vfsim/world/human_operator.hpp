#pragma once
// The simulated operator: a person who holds the handle and wants to move the
// tool along a route at a preferred speed (docs/world-models.md, "Operator").
// - Sees the tool (on the camera's monitor) after a reaction delay, and
//   predicts part of that delay ahead along the route.
// - Pushes along the route at the force that, from practice, gives the speed
//   wanted, slowing in tight turns (two-thirds power law) and when the error
//   looks large (speed-accuracy trade-off).
// - Corrects the error like a PD plus a slow integral (pushing harder when the
//   tool does not go where wanted), in velocity terms, and turns the wanted
//   velocity into a push through the learned force-to-speed law.
// - Adds physiological tremor (8-12 Hz band) and a slow drift.
// - At a target, below what it can see, searches in short gentle pushes.
// - Every parameter varies from subject to subject, drawn from the seed.
// The autonomous "operator" of III-B is AutonomousDriver below.
#include "vfsim/world/curve.hpp"
#include "vfsim/world/random.hpp"

#include <cstdint>
#include <vector>

namespace vfsim::world {

// What a practised user knows of the robot's force-to-speed law: eq. (32)
// for a push along the preferred direction, v = k_f(c f) c f, clamped to v_max.
struct LearnedGain {
  double c = 1.0;        // (m/s)/N
  double s1 = 1.0;
  double s2 = 0.0;       // s/m
  double kappa = 1e9;    // m/s
  double v_max = 1e9;    // m/s
  double speed_for_force(double f_N) const;
  double force_for_speed(double v_m_per_s) const;
  // d(speed)/d(force) for a small sideways push when pushing with f_N.
  double lateral_admittance(double f_N) const;
};

struct OperatorParams {
  double preferred_speed_m_per_s = 0.010;
  double reaction_delay_s = 0.18;          // visuomotor delay
  double anticipation = 0.5;               // fraction of the delay predicted ahead
  double power_law_gain = 0.06;            // v <= K R^(1/3), K in m^(2/3)/s
  double comfort_error_m = 0.3e-3;         // speed halves at this perceived error
  double correction_rate_per_s = 1.5;      // velocity wanted per metre of error, 1/s
  double correction_damping_s = 0.12;      // D time of the correction
  double correction_integral_per_s = 0.6;  // integral rate of the correction, 1/s
  double max_force_N = 10.0;
  double tremor_rms_N = 0.06;              // physiological tremor, 8-12 Hz
  double tremor_frequency_hz = 10.0;
  double tremor_bandwidth_hz = 4.0;
  double drift_rms_N = 0.12;               // slow wander of the push
  double drift_time_constant_s = 1.5;
  // Tremor and drift scale with the exerted force: their rms values above are
  // at noise_reference_force_N, and fall to a floor at zero force.
  double noise_reference_force_N = 2.0;
  double noise_floor_N = 0.1;
  double approach_time_s = 0.6;            // final approach: speed = distance / this
  // Near a target the person cannot see below `visual_resolution_m` (vernier
  // acuity on the monitor: about a fifth of a pixel) nor push more gently than
  // `min_push_N`. Heading for the mark where the push wanted is below that
  // floor, they move in pushes at the floor sized to the distance seen, one
  // every `search_period_s` (at least a push and a reaction delay apart);
  // within the resolution they search in pushes of `search_pulse_s`.
  double visual_resolution_m = 0.013e-3;
  double min_push_N = 0.15;
  double search_pulse_s = 0.12;
  double search_period_s = 0.5;
  // Told that the robot stops by itself on the target (a hard or autonomous
  // fine-positioning scheme; the subjects were told each trial's scenario,
  // III-C), the person keeps pushing along the approach until it stops,
  // instead of aiming at the mark by eye.
  bool push_through = false;
  double probe_force_N = 0.0;              // sideways probing (cone and tube demos)
  double probe_period_s = 4.0;
  double subject_cv = 0.2;                 // spread of the parameters between subjects
  double trial_cv = 0.05;                  // spread between trials of one subject
};

enum class RouteEnd : std::uint8_t { Pass, Stop };

class HumanOperator {
 public:
  // `route` is where the person wants the tool to go (the printed path, or a
  // detour around an obstacle, or a line to a target). `tick_s` is the world
  // step, used to size the delay line.
  HumanOperator(const OperatorParams& mean, const LearnedGain& gain, Curve route, RouteEnd end,
                double tick_s, std::uint64_t subject_seed, std::uint64_t trial_seed);

  // The handle force at time t (base frame, N), given where the tool tip
  // really is now (the person will see it only after the delay).
  Vec3d force(double t_s, const Vec3d& tool_tip_m);
  // Whether the fixture has switched to its finishing segment (a task's
  // target or cone). Finishing (RouteEnd::Stop), the person then feels the
  // guidance lead to the mark and aims at it: from then on the route is the
  // straight line from where the tool was seen then to the mark.
  void set_fixture_finishing(bool finishing);

  const OperatorParams& traits() const { return p_; }  // this subject's drawn values
  const Curve& route() const { return route_; }

 private:
  Vec2d seen(double delay_s) const;

  OperatorParams p_;
  LearnedGain gain_;
  Curve route_;
  RouteEnd end_;
  double tick_s_;
  Random rng_;
  std::vector<Vec2d> history_;  // ring buffer of the tip, one per tick
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::size_t hint_ = 0;
  bool have_hint_ = false;
  bool aim_at_mark_ = false;
  bool have_aim_origin_ = false;
  Vec2d aim_origin_ = Vec2d::Zero();  // where the line to the mark starts
  Vec2d integral_v_ = Vec2d::Zero();  // m/s
  // Tremor: a band-pass resonator per axis driven by white noise.
  Vec2d tremor_x_ = Vec2d::Zero(), tremor_v_ = Vec2d::Zero();
  double tremor_input_gain_ = 0;
  // The resonator's per-step constants (the tick and the traits are fixed).
  double tremor_drive_scale_ = 0;  // tremor_input_gain_ / sqrt(tick)
  double tremor_damping_ = 0;      // 2 zeta w
  double tremor_stiffness_ = 0;    // w^2
  Vec2d drift_N_ = Vec2d::Zero();
  double probe_phase_ = 0;
  double next_plan_s_ = -1e9;
  double drift_elapsed_s_ = 0;
  double next_pulse_s_ = 0;
  double pulse_start_s_ = -1e9;
  double pulse_length_s_ = 0;
  Vec2d hold_N_ = Vec2d::Zero();  // leaning against the tool's own drift between pushes
  Vec2d pulse_dir_ = Vec2d::Zero();
  double turn_speed_limit_ = 1e9;
};

// III-B's autonomous robot: "setting the force based on the observed path
// direction". It pushes with a constant force along the tracker's tangent
// (oriented in the direction of travel); the scenario's v_max sets the speed.
class AutonomousDriver {
 public:
  explicit AutonomousDriver(double force_N) : force_N_(force_N) {}
  // tangent_base: the latest measured tangent in the base frame (unit).
  Vec3d force(const Vec2d& tangent_base, bool have_measurement) const;

 private:
  double force_N_;
};

}  // namespace vfsim::world
