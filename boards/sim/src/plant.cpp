#include "vf/board/sim/plant.hpp"

#include <cmath>

namespace vf::board::sim {

Actuation actuation(const MemoryMotorPwm& motors) {
  Actuation a;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) a.duty[i] = static_cast<double>(motors.duty(i));
  a.enabled = motors.enabled();
  a.brake = motors.brake();
  return a;
}

void MassDamperPlant::step(const Actuation& a, const double (&hand_force_n)[hal::kAxisCount], double dt_s) {
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    double f = hand_force_n[i] - p_.damping_ns_per_m * v_mps_[i];
    if (a.enabled) f += a.duty[i] * p_.newtons_per_duty;
    double dv = f / p_.mass_kg * dt_s;
    if (a.brake) {
      // Friction opposes the motion and cannot reverse it.
      const double stop = p_.brake_force_n / p_.mass_kg * dt_s;
      const double next = v_mps_[i] + dv;
      dv = std::fabs(next) <= stop ? -v_mps_[i] : dv - std::copysign(stop, next);
    }
    v_mps_[i] += dv;
    x_m_[i] += v_mps_[i] * dt_s;
  }
}

void sense(const Plant& plant, const double (&hand_force_n)[hal::kAxisCount], const StageSensing& s,
           MemoryEncoders& encoders, MemoryForceAdc& force) {
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const auto count = static_cast<std::int64_t>(std::floor(plant.position_m(i) * s.counts_per_m));
    encoders.set_count(i, static_cast<std::uint32_t>(count));  // a 32-bit counter: the low 32 bits
  }
  for (std::size_t c = 0; c < hal::kMaxForceChannels; ++c) {
    const double f = c < hal::kAxisCount ? hand_force_n[c] : 0.0;
    force.set_code(c, s.force_bias_codes + static_cast<std::int32_t>(f / s.newtons_per_code));
  }
  force.set_channel_count(6);
}

}  // namespace vf::board::sim
