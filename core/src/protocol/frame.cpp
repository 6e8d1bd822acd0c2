#include "vf/protocol/frame.hpp"

#include "vf/protocol/crc16.hpp"
#include "vf/protocol/messages.hpp"
#include "vf/saturating.hpp"

#include <cstring>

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

bool FrameStreamEncoder::stage(std::uint8_t id, std::uint16_t sequence, const std::uint8_t* payload,
                               std::size_t payload_size, std::size_t start) {
  if (busy_ || payload_size > kMaxPayload) return false;
  raw_[0] = kProtocolVersion;
  raw_[1] = id;
  raw_[2] = static_cast<std::uint8_t>(sequence & 0xFFU);
  raw_[3] = static_cast<std::uint8_t>(sequence >> 8);
  if (payload_size > 0) std::memcpy(raw_ + kHeaderSize, payload, payload_size);
  covered_ = kHeaderSize + payload_size;
  raw_size_ = covered_ + kCrcSize;
  pos_ = 0;
  start_ = start & mask_;
  code_at_ = start_;
  code_ = 1;
  crc_ = kCrcInit;
  busy_ = true;
  return true;
}

bool FrameStreamEncoder::encode_some(std::size_t budget) {
  if (!busy_) return false;
  const std::size_t end = raw_size_ - pos_ > budget ? pos_ + budget : raw_size_;
  // COBS in place: raw byte i goes to wire byte i + 1; a zero becomes the
  // code byte of the block that follows it. (Locals: a store to the ring
  // may alias the members.)
  std::uint8_t* const ring = ring_;
  const std::size_t mask = mask_;
  std::size_t code_at = code_at_;
  unsigned code = code_;  // at most 1 + kMaxFrame: a frame fits one block
  std::size_t at = start_ + pos_ + 1;
  const auto put = [&](std::uint8_t b) {
    if (b == 0) {
      ring[code_at] = static_cast<std::uint8_t>(code);
      code_at = at & mask;
      code = 1;
    } else {
      ring[at & mask] = b;
      ++code;
    }
    ++at;
  };
  // The covered bytes of this slice, CRC'd in the same pass; once they are
  // complete, the CRC's two bytes join the frame.
  const std::size_t crc_end = end < covered_ ? end : covered_;
  std::uint32_t crc = crc_;
  std::size_t i = pos_;
  // bound: kMaxFrame (crc_end is within the staged frame)
  for (; i < crc_end; ++i) {
    const std::uint8_t b = raw_[i];
    crc = (crc >> 8) ^ kCrc16Tables.byte[(crc ^ b) & 0xFFU];
    put(b);
  }
  crc_ = static_cast<std::uint16_t>(crc);
  if (end > covered_ && pos_ <= covered_) {
    raw_[covered_] = static_cast<std::uint8_t>(crc & 0xFFU);
    raw_[covered_ + 1] = static_cast<std::uint8_t>(crc >> 8);
  }
  // bound: kCrcSize (the CRC's bytes after the covered ones)
  for (; i < end; ++i) put(raw_[i]);
  code_at_ = code_at;
  code_ = static_cast<std::uint8_t>(code);
  pos_ = end;
  if (pos_ < raw_size_) return false;
  ring[code_at] = static_cast<std::uint8_t>(code);
  ring[(start_ + raw_size_ + 1) & mask] = kDelimiter;
  busy_ = false;
  return true;
}

std::uint32_t DecoderCounters::dropped() const {
  std::uint32_t sum = crc_errors;
  saturating_add(sum, length_errors);
  saturating_add(sum, version_errors);
  saturating_add(sum, unknown_id_errors);
  saturating_add(sum, cobs_errors);
  return sum;
}

namespace {

// True when one of the word's four bytes is zero (exact for "any": a borrow
// reaches bit 7 of a byte only below a zero byte).
inline bool has_zero_byte(std::uint32_t w) { return ((w - 0x01010101U) & ~w & 0x80808080U) != 0; }

// How many bytes at the start of data[0, size) are not a delimiter.
std::size_t run_length(const std::uint8_t* data, std::size_t size) {
  std::size_t n = 0;
  // bound: size / 4 words (size is at most HostLink::kMaxBytesPerPoll in a tick)
  for (; size - n >= 4; n += 4) {
    std::uint32_t word = 0;
    std::memcpy(&word, data + n, sizeof word);
    if (has_zero_byte(word)) break;
  }
  // bound: 4 bytes (the word with the delimiter, or the last 3 of size)
  while (n < size && data[n] != kDelimiter) ++n;
  return n;
}

}  // namespace

void FrameDecoder::reset() {
  stored_ = 0;
  crc_end_ = 1;
  crc_ = kCrcInit;
  code_in_ = 0;
  started_ = false;
  overflow_ = false;
}

bool FrameDecoder::push(std::uint8_t byte) {
  bool frame_done = false;
  (void)push(&byte, 1, frame_done);
  return frame_done;
}

std::size_t FrameDecoder::push(const std::uint8_t* data, std::size_t size, bool& frame_done) {
  frame_done = false;
  std::size_t i = 0;
  // bound: kMaxBytesPerPoll in a tick (each pass takes a run and the delimiter after it)
  while (i < size) {
    const std::size_t run = run_length(data + i, size - i);
    append(data + i, run);
    i += run;
    if (i == size) break;
    ++i;  // the delimiter
    const bool ok = finish();
    reset();
    if (ok) {
      frame_done = true;
      return i;
    }
  }
  return size;
}

void FrameDecoder::append(const std::uint8_t* run, std::size_t size) {
  if (size == 0) return;
  started_ = true;
  const std::size_t start = stored_;
  const std::size_t room = kCapacity - start;
  const std::size_t kept = size < room ? size : room;
  if (kept < size) overflow_ = true;  // consumed up to the delimiter, dropped there
  if (kept > 0) std::memcpy(buffer_ + start, run, kept);
  stored_ = start + kept;
  // The run's code bytes: a code byte n opens a block of n - 1 data bytes,
  // and stands for the zero that ends the block before it (the first one
  // for nothing: it is not part of the decoded frame).
  std::size_t at = code_in_;
  // bound: size blocks (each code byte is at least 1)
  while (at < size) {
    const std::uint8_t code = run[at];
    if (at < kept) buffer_[start + at] = 0;
    // A block of 254 data bytes (no zero after it) is longer than any
    // frame: the frame is dropped, as cut (COBS) or too long.
    if (code == 0xFF) overflow_ = true;
    at += code;
  }
  code_in_ = static_cast<std::uint8_t>(at - size);  // below 255: the last code byte was in the run
  if (!overflow_) {
    crc_ = crc16_update(crc_, buffer_ + crc_end_, stored_ - crc_end_);
    crc_end_ = stored_;
  }
}

bool FrameDecoder::finish() {
  if (!started_) return false;  // back-to-back delimiters: an empty frame is no error
  if (code_in_ != 0) {
    saturating_add(counters_.cobs_errors);  // a delimiter inside a block
    return false;
  }
  const std::size_t size = stored_ - 1;  // the decoded frame: buffer_[1, stored_)
  if (overflow_ || size < kHeaderSize + kCrcSize) {
    saturating_add(counters_.length_errors);
    return false;
  }
  if (crc_ != 0) {
    saturating_add(counters_.crc_errors);
    return false;
  }
  const std::uint8_t* const raw = buffer_ + 1;
  if (raw[0] != kProtocolVersion) {
    saturating_add(counters_.version_errors);
    return false;
  }
  if (!is_known_message(raw[1])) {
    saturating_add(counters_.unknown_id_errors);
    return false;
  }
  const std::size_t payload_size = size - kHeaderSize - kCrcSize;
  if (!payload_size_allowed(raw[1], payload_size)) {
    saturating_add(counters_.length_errors);
    return false;
  }
  frame_.version = raw[0];
  frame_.id = raw[1];
  frame_.sequence = static_cast<std::uint16_t>(raw[2] | (raw[3] << 8));
  frame_.payload = raw + kHeaderSize;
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
