#include "vf/protocol/frame.hpp"

#include "vf/protocol/crc16.hpp"
#include "vf/protocol/messages.hpp"
#include "vf/saturating.hpp"

namespace vf::protocol {

std::size_t encode_frame(std::uint8_t id, std::uint16_t sequence, const std::uint8_t* payload,
                         std::size_t payload_size, std::uint8_t* out, std::size_t capacity) {
  if (payload_size > kMaxPayload) return 0;
  std::uint8_t raw[kMaxFrame];
  raw[0] = kProtocolVersion;
  raw[1] = id;
  raw[2] = static_cast<std::uint8_t>(sequence & 0xFFU);
  raw[3] = static_cast<std::uint8_t>(sequence >> 8);
  // bound: kMaxPayload (checked above)
  for (std::size_t i = 0; i < payload_size; ++i) raw[kHeaderSize + i] = payload[i];
  const std::size_t covered = kHeaderSize + payload_size;
  const std::uint16_t crc = crc16(raw, covered);
  raw[covered] = static_cast<std::uint8_t>(crc & 0xFFU);
  raw[covered + 1] = static_cast<std::uint8_t>(crc >> 8);
  const std::size_t raw_size = covered + kCrcSize;
  if (capacity < cobs_max_encoded_size(raw_size) + 1) return 0;
  const std::size_t n = cobs_encode(raw, raw_size, out, capacity - 1);
  out[n] = kDelimiter;
  return n + 1;
}

std::uint32_t DecoderCounters::dropped() const {
  std::uint32_t sum = crc_errors;
  saturating_add(sum, length_errors);
  saturating_add(sum, version_errors);
  saturating_add(sum, unknown_id_errors);
  saturating_add(sum, cobs_errors);
  return sum;
}

void FrameDecoder::reset() {
  size_ = 0;
  block_remaining_ = 0;
  block_adds_zero_ = false;
  started_ = false;
  overflow_ = false;
}

void FrameDecoder::append(std::uint8_t byte) {
  if (size_ < kMaxFrame) {
    buffer_[size_++] = byte;
  } else {
    overflow_ = true;  // keep consuming until the delimiter; the frame is dropped there
  }
}

bool FrameDecoder::push(std::uint8_t byte) {
  if (byte == kDelimiter) return finish();
  if (started_ && block_remaining_ > 0) {
    append(byte);
    --block_remaining_;
    return false;
  }
  // A code byte: it opens a block of (byte - 1) data bytes. The block before
  // it, unless it was a full 254-byte block, ended with an implied zero.
  if (started_ && block_adds_zero_) append(0);
  started_ = true;
  block_remaining_ = static_cast<std::uint8_t>(byte - 1U);
  block_adds_zero_ = byte != 0xFF;
  return false;
}

bool FrameDecoder::finish() {
  if (!started_) return false;  // back-to-back delimiters: an empty frame is no error
  const bool cut = block_remaining_ != 0;
  const bool overflow = overflow_;
  const std::size_t size = size_;
  reset();
  if (cut) {
    saturating_add(counters_.cobs_errors);
    return false;
  }
  if (overflow || size < kHeaderSize + kCrcSize) {
    saturating_add(counters_.length_errors);
    return false;
  }
  const std::size_t covered = size - kCrcSize;
  const auto received_crc =
      static_cast<std::uint16_t>(buffer_[covered] | (buffer_[covered + 1] << 8));
  if (crc16(buffer_, covered) != received_crc) {
    saturating_add(counters_.crc_errors);
    return false;
  }
  if (buffer_[0] != kProtocolVersion) {
    saturating_add(counters_.version_errors);
    return false;
  }
  if (!is_known_message(buffer_[1])) {
    saturating_add(counters_.unknown_id_errors);
    return false;
  }
  const std::size_t payload_size = covered - kHeaderSize;
  if (!payload_size_allowed(buffer_[1], payload_size)) {
    saturating_add(counters_.length_errors);
    return false;
  }
  frame_.version = buffer_[0];
  frame_.id = buffer_[1];
  frame_.sequence = static_cast<std::uint16_t>(buffer_[2] | (buffer_[3] << 8));
  frame_.payload = buffer_ + kHeaderSize;
  frame_.payload_size = payload_size;
  saturating_add(counters_.frames_ok);
  return true;
}

SequenceEvent SequenceTracker::observe(std::uint16_t sequence) {
  saturating_add(counters_.received);
  if (!seen_) {
    seen_ = true;
    last_ = sequence;
    return SequenceEvent::First;
  }
  const auto ahead = static_cast<std::uint16_t>(sequence - last_);
  if (ahead == 1) {
    last_ = sequence;
    return SequenceEvent::InOrder;
  }
  if (ahead == 0) {
    saturating_add(counters_.duplicates);
    return SequenceEvent::Duplicate;
  }
  if (ahead < 0x8000U) {
    saturating_add(counters_.gaps);
    saturating_add(counters_.lost, ahead - 1U);
    last_ = sequence;
    return SequenceEvent::Gap;
  }
  saturating_add(counters_.reordered);
  return SequenceEvent::Reordered;
}

}  // namespace vf::protocol
