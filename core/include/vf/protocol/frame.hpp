#pragma once
// The frame layer (docs/protocol.md, "Frame"):
//
//   wire:  COBS( version | id | seq_lo | seq_hi | payload... | crc_lo | crc_hi ) 0x00
//
// The CRC-16/MCRF4XX covers version, id, sequence and payload. The decoder is
// incremental, one byte at a time, with a static buffer: a frame with a bad
// CRC, length, version or an unknown id is dropped and counted, and the
// decoder resynchronises at the next 0x00. It never allocates, never reads or
// writes out of bounds, and consumes every byte in constant time.
#include "vf/protocol/cobs.hpp"

#include <cstddef>
#include <cstdint>

namespace vf::protocol {

constexpr std::uint8_t kProtocolVersion = 1;
constexpr std::uint8_t kDelimiter = 0x00;
constexpr std::size_t kHeaderSize = 4;  // version, id, sequence (u16 LE)
constexpr std::size_t kCrcSize = 2;
constexpr std::size_t kMaxPayload = 240;
constexpr std::size_t kMaxFrame = kHeaderSize + kMaxPayload + kCrcSize;
// The most bytes one frame takes on the wire, delimiter included.
constexpr std::size_t kMaxWireFrame = cobs_max_encoded_size(kMaxFrame) + 1;

// Builds one wire frame (COBS bytes and the trailing delimiter) into `out`.
// Returns its size, or 0 when the payload is too long or `capacity` too small.
std::size_t encode_frame(std::uint8_t id, std::uint16_t sequence, const std::uint8_t* payload,
                         std::size_t payload_size, std::uint8_t* out, std::size_t capacity);

struct FrameView {
  std::uint8_t version = 0;
  std::uint8_t id = 0;
  std::uint16_t sequence = 0;
  const std::uint8_t* payload = nullptr;
  std::size_t payload_size = 0;
};

// Every counter saturates instead of wrapping.
struct DecoderCounters {
  std::uint32_t frames_ok = 0;
  std::uint32_t crc_errors = 0;
  std::uint32_t length_errors = 0;   // shorter than header + CRC, longer than kMaxFrame,
                                     // or a payload size the message id does not allow
  std::uint32_t version_errors = 0;
  std::uint32_t unknown_id_errors = 0;
  std::uint32_t cobs_errors = 0;     // a delimiter inside a COBS block (frame cut short)
  std::uint32_t dropped() const;     // sum of the error counters (saturating)
};

class FrameDecoder {
 public:
  // Feeds one received byte. Returns true when the byte completed a valid
  // frame; frame() then describes it until the next push().
  bool push(std::uint8_t byte);
  const FrameView& frame() const { return frame_; }
  const DecoderCounters& counters() const { return counters_; }
  // Forgets a partial frame (as if a delimiter had arrived, without counting).
  void reset();

 private:
  bool finish();
  void append(std::uint8_t byte);

  std::uint8_t buffer_[kMaxFrame] = {};
  std::size_t size_ = 0;
  std::uint8_t block_remaining_ = 0;  // data bytes left in the current COBS block
  bool block_adds_zero_ = false;      // the current block ends with an implied 0x00
  bool started_ = false;              // at least one byte since the last delimiter
  bool overflow_ = false;
  FrameView frame_;
  DecoderCounters counters_;
};

// What the sequence number of a new frame says about the stream.
enum class SequenceEvent : std::uint8_t { First, InOrder, Gap, Duplicate, Reordered };

struct SequenceCounters {
  std::uint32_t received = 0;
  std::uint32_t lost = 0;        // frames skipped over by gaps
  std::uint32_t gaps = 0;
  std::uint32_t duplicates = 0;
  std::uint32_t reordered = 0;   // older than the newest seen (not a duplicate of it)
};

// Follows one sender's 16-bit sequence numbers across their wrap. A jump
// forward of less than half the number space is a gap; anything else is old.
class SequenceTracker {
 public:
  SequenceEvent observe(std::uint16_t sequence);
  const SequenceCounters& counters() const { return counters_; }
  void reset() { *this = SequenceTracker(); }

 private:
  bool seen_ = false;
  std::uint16_t last_ = 0;
  SequenceCounters counters_;
};

}  // namespace vf::protocol
