#pragma once
// Deterministic random draws for property tests. Each draw is its own
// statement: argument evaluation order differs between compilers.
#include "vf/types.hpp"

#include <cstdint>

namespace vf_test {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ULL + 1) {}
  std::uint64_t next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    return state_;
  }
  // Uniform in [lo, hi).
  float uniform(float lo, float hi) {
    const double u = static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
    return static_cast<float>(static_cast<double>(lo) + u * static_cast<double>(hi - lo));
  }
  vf::Vec3 vec3(float lo, float hi) {
    vf::Vec3 v;
    v.x() = uniform(lo, hi);
    v.y() = uniform(lo, hi);
    v.z() = uniform(lo, hi);
    return v;
  }

 private:
  std::uint64_t state_;
};

}  // namespace vf_test
