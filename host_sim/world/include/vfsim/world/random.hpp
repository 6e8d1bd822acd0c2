#pragma once
// Deterministic random numbers for the world: every noise source owns one
// generator whose seed is derived from the scenario seed and a stream name,
// so adding a noise source never changes the draws of another.
#include <cstdint>
#include <string_view>

namespace vfsim::world {

// SplitMix64 finaliser: a well-mixed 64-bit hash of its input.
std::uint64_t mix64(std::uint64_t x);
// Seed for stream `name` (e.g. "camera") of a run, and optionally a subject
// and trial index. Same inputs, same seed, on every platform.
std::uint64_t derive_seed(std::uint64_t seed, std::string_view name, std::uint64_t a = 0,
                          std::uint64_t b = 0);

// xoshiro256** (Blackman & Vigna, 2018) with Gaussians by Marsaglia's polar method.
class Random {
 public:
  explicit Random(std::uint64_t seed = 1);
  std::uint64_t next_u64();
  double uniform();                       // [0, 1)
  double uniform(double lo, double hi);   // [lo, hi)
  double gaussian();                      // N(0, 1)
  double gaussian(double mean, double sd) { return mean + sd * gaussian(); }
  // Approximately N(0, 1) from one 64-bit draw: the Irwin-Hall sum of four
  // 16-bit uniforms, centred and scaled to unit variance (tails end at
  // +-3.46). For per-sample converter noise, where it is 5x cheaper.
  double gaussian_fast();
  // A positive factor with mean 1 and coefficient of variation `cv`
  // (log-normal): the subject-to-subject spread of a parameter.
  double spread(double cv);

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0;
};

// The per-draw functions are here, inline: the world draws several numbers
// every tick (force sensor, operator), and the call cost was a few percent
// of a tick (docs/benchmarks.md).
inline std::uint64_t Random::next_u64() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

inline double Random::uniform() { return static_cast<double>(next_u64() >> 11) * (1.0 / 9007199254740992.0); }

inline double Random::gaussian_fast() {
  const std::uint64_t r = next_u64();
  const double sum = static_cast<double>((r & 0xFFFF) + ((r >> 16) & 0xFFFF) + ((r >> 32) & 0xFFFF) + (r >> 48));
  // Each term is uniform on {0..65535}: mean 32767.5, variance (65536^2 - 1) / 12.
  constexpr double kMean = 4 * 32767.5;
  constexpr double kSd = 37837.2269;  // sqrt(4 (65536^2 - 1) / 12)
  return (sum - kMean) / kSd;
}

}  // namespace vfsim::world
