#pragma once
// Consistent Overhead Byte Stuffing: removes every 0x00 from a frame so that
// 0x00 can delimit frames on the wire. n bytes encode to at most
// n + n / 254 + 1 bytes. Decoding is incremental, inside FrameDecoder.
#include <cstddef>
#include <cstdint>

namespace vf::protocol {

constexpr std::size_t cobs_max_encoded_size(std::size_t size) { return size + size / 254 + 1; }

// Encodes `size` bytes into `out` (no delimiter). Returns the encoded size,
// or 0 when `capacity` is too small.
std::size_t cobs_encode(const std::uint8_t* data, std::size_t size, std::uint8_t* out,
                        std::size_t capacity);

}  // namespace vf::protocol
