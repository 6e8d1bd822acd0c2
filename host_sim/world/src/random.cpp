#include "vfsim/world/random.hpp"

#include <cmath>

namespace vfsim::world {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

std::uint64_t derive_seed(std::uint64_t seed, std::string_view name, std::uint64_t a,
                          std::uint64_t b) {
  // FNV-1a of the stream name, then mixed with the indices.
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (char c : name) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 0x100000001B3ULL;
  }
  return mix64(mix64(mix64(seed) ^ h) ^ mix64(a + 0x1234567ULL)) ^ mix64(b + 0x89ABCDEFULL);
}

Random::Random(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) {
    x = mix64(x);
    s = x;
  }
}

double Random::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

double Random::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Marsaglia's polar method: two normals per accepted pair, no trigonometry.
  double u = 0, v = 0, q = 0;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    q = u * u + v * v;
  } while (q >= 1.0 || q == 0.0);
  const double scale = std::sqrt(-2.0 * std::log(q) / q);
  spare_ = v * scale;
  has_spare_ = true;
  return u * scale;
}

double Random::spread(double cv) {
  if (cv <= 0) return 1.0;
  const double sigma2 = std::log(1.0 + cv * cv);
  const double z = gaussian();
  return std::exp(std::sqrt(sigma2) * z - 0.5 * sigma2);
}

}  // namespace vfsim::world
