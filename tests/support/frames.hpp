#pragma once
// Test helpers around the protocol: encode messages into a byte stream and
// decode a stream back into frames. Test code, so std::vector is fine here
// (never inside a counted allocation scope).
#include "vf/protocol/messages.hpp"

#include <cstdint>
#include <vector>

namespace vf_test {

using Bytes = std::vector<std::uint8_t>;

// Appends one wire frame of m (with the given sequence number) to out.
template <class M>
void append_frame(Bytes& out, const M& m, std::uint16_t sequence) {
  vf::protocol::MessageEncoder e;
  e.set_next_sequence(sequence);
  std::uint8_t wire[vf::protocol::kMaxWireFrame];
  const std::size_t n = e.encode(m, wire, sizeof wire);
  out.insert(out.end(), wire, wire + n);
}

template <class M>
Bytes frame_of(const M& m, std::uint16_t sequence = 0) {
  Bytes b;
  append_frame(b, m, sequence);
  return b;
}

struct DecodedFrame {
  std::uint8_t id;
  std::uint16_t sequence;
  Bytes payload;
};

// Feeds every byte to the decoder and collects the frames it completes.
inline std::vector<DecodedFrame> decode_all(vf::protocol::FrameDecoder& d, const std::uint8_t* data,
                                            std::size_t size) {
  std::vector<DecodedFrame> frames;
  for (std::size_t i = 0; i < size; ++i) {
    if (d.push(data[i])) {
      const vf::protocol::FrameView& f = d.frame();
      frames.push_back({f.id, f.sequence, Bytes(f.payload, f.payload + f.payload_size)});
    }
  }
  return frames;
}

inline std::vector<DecodedFrame> decode_all(vf::protocol::FrameDecoder& d, const Bytes& b) {
  return decode_all(d, b.data(), b.size());
}

// Decodes a collected frame's payload as M.
template <class M>
bool payload_as(const DecodedFrame& f, M& m) {
  return f.id == static_cast<std::uint8_t>(M::kId) &&
         vf::protocol::decode_payload(f.payload.data(), f.payload.size(), m);
}

}  // namespace vf_test
