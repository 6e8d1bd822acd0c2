#include "vf/protocol/cobs.hpp"

namespace vf::protocol {

std::size_t cobs_encode(const std::uint8_t* data, std::size_t size, std::uint8_t* out,
                        std::size_t capacity) {
  if (capacity < cobs_max_encoded_size(size)) return 0;
  std::size_t code_at = 0;  // where the current block's code byte goes
  std::size_t n = 1;
  std::uint8_t code = 1;    // 1 + data bytes in the current block
  // bound: kMaxFrame (every caller encodes one frame)
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0) {
      out[code_at] = code;
      code_at = n++;
      code = 1;
      continue;
    }
    out[n++] = data[i];
    ++code;
    // A full block of 254 bytes has no implied zero; open the next block
    // only if data follows, so the encoding is the canonical one.
    if (code == 0xFF && i + 1 < size) {
      out[code_at] = code;
      code_at = n++;
      code = 1;
    }
  }
  out[code_at] = code;
  return n;
}

}  // namespace vf::protocol
