#pragma once
// CRC-16/MCRF4XX: polynomial 0x1021 (x^16 + x^12 + x^5 + 1) processed
// bit-reflected (0x8408), initial value 0xFFFF, reflected output, no final
// XOR. Check value: "123456789" -> 0x6F91. It is the CCITT polynomial that
// catches every burst of up to 16 bits, and it has a well-known catalogue
// name, so host tools in any language can reproduce it.
#include <cstddef>
#include <cstdint>

namespace vf::protocol {

constexpr std::uint16_t kCrcInit = 0xFFFF;

// The tables of the one-byte step and of two bytes at once (crc16.cpp).
struct Crc16Tables {
  std::uint16_t byte[256];
  std::uint16_t pair[256];
};
extern const Crc16Tables kCrc16Tables;

// Continues a CRC over more bytes: crc16_update(kCrcInit, data, n) is the CRC
// of data; crc16_update(crc16_update(kCrcInit, a, n), b, m) that of a then b.
std::uint16_t crc16_update(std::uint16_t crc, const std::uint8_t* data, std::size_t size);

inline std::uint16_t crc16(const std::uint8_t* data, std::size_t size) {
  return crc16_update(kCrcInit, data, size);
}

}  // namespace vf::protocol
