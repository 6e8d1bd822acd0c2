#pragma once
// The frame layer (docs/protocol.md, "Frame"):
//
//   wire:  COBS( version | id | seq_lo | seq_hi | payload... | crc_lo | crc_hi ) 0x00
//
// The CRC-16/MCRF4XX covers version, id, sequence and payload. The decoder is
// incremental, with a static buffer: a frame with a bad CRC, length, version
// or an unknown id is dropped and counted, and the decoder resynchronises at
// the next 0x00. It never allocates and never reads or writes out of bounds.
// It takes what arrived a run at a time (the bytes up to the next delimiter):
// it copies the run, zeroes its code bytes (one step per COBS block) and runs
// the CRC over it, so a frame costs about the same whether it arrives whole
// or a byte at a time, and its delimiter no more than a few of its bytes.
// The encoder builds a frame whole (encode_frame) or a bounded number of
// bytes at a time (FrameStreamEncoder).
#include "vf/protocol/cobs.hpp"
#include "vf/protocol/crc16.hpp"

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

// One frame encoded a bounded number of bytes at a time into a ring buffer
// (a transmit queue), with the same bytes as encode_frame. stage() takes the
// header and payload; each encode_some() CRCs and COBS-encodes at most
// `budget` of the frame's bytes where they go on the wire. A frame is
// shorter than a COBS block, so it takes its size + 2 bytes on the wire (one
// code byte, the delimiter), known when it is staged: the queue reserves that
// room and sends nothing of it until the frame is complete.
class FrameStreamEncoder {
 public:
  static_assert(kMaxFrame < 254, "a frame fits one COBS block");
  // `ring` has `capacity` bytes, a power of two; a frame starts at any offset
  // and wraps at the end.
  FrameStreamEncoder(std::uint8_t* ring, std::size_t capacity) : ring_(ring), mask_(capacity - 1) {}
  FrameStreamEncoder(const FrameStreamEncoder&) = delete;
  FrameStreamEncoder& operator=(const FrameStreamEncoder&) = delete;

  // Stages a frame whose first wire byte goes at ring offset `start` (taken
  // modulo the capacity). False, and nothing staged, when the payload is
  // too long or a frame is in progress.
  bool stage(std::uint8_t id, std::uint16_t sequence, const std::uint8_t* payload, std::size_t payload_size,
             std::size_t start);
  // Encodes up to `budget` more of the frame's bytes (the delimiter with the
  // last); true when the frame is complete.
  bool encode_some(std::size_t budget);
  bool busy() const { return busy_; }
  // The staged frame's bytes on the wire, delimiter included.
  std::size_t wire_size() const { return raw_size_ + 2; }
  // The ring offset of its first wire byte, as staged.
  std::size_t start() const { return start_; }

 private:
  std::uint8_t* ring_;
  std::size_t mask_;
  std::uint8_t raw_[kMaxFrame] = {};  // header, payload, CRC (appended when reached)
  std::size_t raw_size_ = 0;
  std::size_t covered_ = 0;           // bytes the CRC covers
  std::size_t pos_ = 0;               // raw bytes encoded so far
  std::size_t start_ = 0;
  std::size_t code_at_ = 0;           // ring offset of the open block's code byte
  std::uint8_t code_ = 1;             // 1 + data bytes in the open block
  std::uint16_t crc_ = kCrcInit;
  bool busy_ = false;
};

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
  // Feeds received bytes up to and including the first that completes a
  // valid frame (then `frame_done` is true and frame() describes it until
  // the next push()); returns how many bytes it consumed, all of them when
  // none completed a frame.
  std::size_t push(const std::uint8_t* data, std::size_t size, bool& frame_done);
  const FrameView& frame() const { return frame_; }
  const DecoderCounters& counters() const { return counters_; }
  // Forgets a partial frame (as if a delimiter had arrived, without counting).
  void reset();

 private:
  // A frame shorter than a COBS block takes one code byte more than its
  // size on the wire, delimiter aside.
  static constexpr std::size_t kCapacity = kMaxFrame + 1;
  // Takes the run of `size` bytes (no delimiter among them) that continues
  // the frame being received.
  void append(const std::uint8_t* run, std::size_t size);
  bool finish();

  // The frame's COBS bytes as they arrived, each code byte replaced by the
  // zero it stands for: the decoded frame is buffer_[1, stored_).
  std::uint8_t buffer_[kCapacity] = {};
  std::size_t stored_ = 0;
  std::size_t crc_end_ = 1;          // buffer_[1, crc_end_) is in crc_
  // The CRC over the decoded bytes: run over the received CRC too, a frame
  // that arrived intact leaves 0 (the CRC's residue; no final XOR).
  std::uint16_t crc_ = kCrcInit;
  std::uint8_t code_in_ = 0;         // bytes until the next code byte (0: the next byte is one)
  bool started_ = false;             // at least one byte since the last delimiter
  bool overflow_ = false;            // longer than kMaxFrame (or a 254-byte block): dropped at the delimiter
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
