#include "vfsim/world/sha256.hpp"

#include <array>
#include <cstdint>

namespace vfsim::world {

Sha256::Sha256() { sha256_init(&ctx_); }

void Sha256::update(const void* data, std::size_t size) {
  sha256_update(&ctx_, size, static_cast<const std::uint8_t*>(data));
}

std::string Sha256::hex() {
  std::array<std::uint8_t, SHA256_DIGEST_SIZE> digest{};
  sha256_digest(&ctx_, digest.size(), digest.data());
  static const char* const digits = "0123456789abcdef";
  std::string s;
  s.reserve(2 * digest.size());
  for (const std::uint8_t b : digest) {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

}  // namespace vfsim::world
