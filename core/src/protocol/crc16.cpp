#include "vf/protocol/crc16.hpp"

namespace vf::protocol {
namespace {

constexpr std::uint16_t kReflectedPolynomial = 0x8408;  // 0x1021 bit-reversed

struct CrcTable {
  std::uint16_t entry[256];
};

constexpr CrcTable make_table() {
  CrcTable t{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned crc = i;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1U) != 0 ? (crc >> 1) ^ kReflectedPolynomial : crc >> 1;
    t.entry[i] = static_cast<std::uint16_t>(crc);
  }
  return t;
}

constexpr CrcTable kTable = make_table();

}  // namespace

std::uint16_t crc16_update(std::uint16_t crc, const std::uint8_t* data, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i) {
    crc = static_cast<std::uint16_t>((crc >> 8) ^ kTable.entry[(crc ^ data[i]) & 0xFFU]);
  }
  return crc;
}

}  // namespace vf::protocol
