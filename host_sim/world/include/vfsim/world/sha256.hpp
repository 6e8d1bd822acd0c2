#pragma once
// SHA-256 (FIPS 180-4), incremental, for the hashes summary.json reports.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace vfsim::world {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  std::array<std::uint8_t, 32> finish();
  std::string hex();  // finish() as lowercase hex

 private:
  void block(const std::uint8_t* p);
  std::uint32_t h_[8];
  std::uint8_t buf_[64];
  std::size_t buf_len_ = 0;
  std::uint64_t total_ = 0;
};

}  // namespace vfsim::world
