#pragma once
// SHA-256 (FIPS 180-4), incremental, for the hashes summary.json reports:
// Nettle's sha256 behind a small value type (a copy hashes on from the same
// state, so a running hash can be read without ending it).
#include <nettle/sha2.h>

#include <cstddef>
#include <string>

namespace vfsim::world {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  // The digest as lowercase hex; the hash starts again afterwards.
  std::string hex();

 private:
  sha256_ctx ctx_{};
};

}  // namespace vfsim::world
