#include "vf/protocol/crc16.hpp"

namespace vf::protocol {
namespace {

constexpr std::uint16_t kReflectedPolynomial = 0x8408;  // 0x1021 bit-reversed

// Two bytes per step ("slicing by 2"): with x = crc ^ (b0 | b1 << 8), two
// byte steps give byte[x1] ^ pair[x0], where byte[] is the one-byte table and
// pair[i] = (byte[i] >> 8) ^ byte[byte[i] & 0xFF] (the CRC is linear, and a
// zero byte leaves a zero state unchanged). The two look-ups are
// independent, so a frame costs about half the time of one look-up a byte:
// telemetry framing was the largest single cost of the world's tick
// (docs/benchmarks.md). The second table costs 512 bytes of flash.
constexpr Crc16Tables make_tables() {
  Crc16Tables t{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned crc = i;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1U) != 0 ? (crc >> 1) ^ kReflectedPolynomial : crc >> 1;
    t.byte[i] = static_cast<std::uint16_t>(crc);
  }
  for (unsigned i = 0; i < 256; ++i) {
    t.pair[i] = static_cast<std::uint16_t>((t.byte[i] >> 8) ^ t.byte[t.byte[i] & 0xFFU]);
  }
  return t;
}

}  // namespace

constexpr Crc16Tables kCrc16Tables = make_tables();

std::uint16_t crc16_update(std::uint16_t crc, const std::uint8_t* data, std::size_t size) {
  std::uint32_t c = crc;
  const std::uint8_t* p = data;
  const std::uint8_t* const pairs_end = data + (size & ~std::size_t{1});
  // bound: kMaxFrame / 2 (every caller checks one frame)
  for (; p != pairs_end; p += 2) {
    c ^= static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8);
    c = static_cast<std::uint32_t>(kCrc16Tables.byte[c >> 8]) ^ kCrc16Tables.pair[c & 0xFFU];
  }
  if ((size & 1U) != 0) c = (c >> 8) ^ kCrc16Tables.byte[(c ^ *p) & 0xFFU];
  return static_cast<std::uint16_t>(c);
}

}  // namespace vf::protocol
