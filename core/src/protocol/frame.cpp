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
  // The CRC over the covered bytes of this slice; once it is complete, its
  // two bytes join the frame.
  const std::size_t crc_end = end < covered_ ? end : covered_;
  if (pos_ < crc_end) crc_ = crc16_update(crc_, raw_ + pos_, crc_end - pos_);
  if (end > covered_ && pos_ <= covered_) {
    raw_[covered_] = static_cast<std::uint8_t>(crc_ & 0xFFU);
    raw_[covered_ + 1] = static_cast<std::uint8_t>(crc_ >> 8);
  }
  // COBS in place: raw byte i goes to wire byte i + 1; a zero becomes the
  // code byte of the block that follows it.
  // bound: kMaxWireFrame (end is within the staged frame)
  for (std::size_t i = pos_; i < end; ++i) {
    const std::size_t at = (start_ + i + 1) & mask_;
    const std::uint8_t b = raw_[i];
    if (b == 0) {
      ring_[code_at_] = code_;
      code_at_ = at;
      code_ = 1;
    } else {
      ring_[at] = b;
      ++code_;
    }
  }
  pos_ = end;
  if (pos_ < raw_size_) return false;
  ring_[code_at_] = code_;
  ring_[(start_ + raw_size_ + 1) & mask_] = kDelimiter;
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

void FrameDecoder::reset() {
  state_ = State();
}

bool FrameDecoder::push(std::uint8_t byte) {
  bool frame_done = false;
  (void)push(&byte, 1, frame_done);
  return frame_done;
}

std::size_t FrameDecoder::push(const std::uint8_t* data, std::size_t size, bool& frame_done) {
  frame_done = false;
  State st = state_;  // in registers for the loop; stored back at the end
  // bound: kMaxBytesPerPoll in a tick (HostLink::poll reads at most that)
  for (std::size_t i = 0; i < size; ++i) {
    const std::uint8_t b = data[i];
    if (b == kDelimiter) {
      const State received = st;
      st = State();
      state_ = st;
      if (finish(received)) {
        frame_done = true;
        return i + 1;
      }
      continue;
    }
    if (st.started && st.block_remaining > 0 && st.size < kMaxFrame) {
      // Inside a block: its data bytes as they are, up to the block's end,
      // the buffer's, the input's or a delimiter (the loop's next byte).
      std::size_t run = st.block_remaining;
      if (run > size - i) run = size - i;
      if (run > kMaxFrame - st.size) run = kMaxFrame - st.size;
      std::size_t j = 0;
      // bound: kMaxFrame (run is at most what the buffer has left)
      for (; j < run; ++j) {
        const std::uint8_t d = data[i + j];
        if (d == kDelimiter) break;
        buffer_[st.size + j] = d;
        st.crc = crc16_step(st.crc, d);
      }
      st.size += j;
      st.block_remaining = static_cast<std::uint8_t>(st.block_remaining - j);
      i += j - 1;  // j >= 1: data[i] is no delimiter
      continue;
    }
    std::uint8_t data_byte = b;
    if (!st.started || st.block_remaining == 0) {
      // A code byte: it opens a block of (b - 1) data bytes. The block
      // before it, unless it was a full 254-byte block, ended with an
      // implied zero.
      const bool zero = st.started && st.block_adds_zero;
      st.started = true;
      st.block_remaining = static_cast<std::uint8_t>(b - 1U);
      st.block_adds_zero = b != 0xFF;
      if (!zero) continue;
      data_byte = 0;
    } else {
      --st.block_remaining;
    }
    if (st.size < kMaxFrame) {
      buffer_[st.size++] = data_byte;
      st.crc = crc16_step(st.crc, data_byte);
    } else {
      st.overflow = true;  // keep consuming until the delimiter; the frame is dropped there
    }
  }
  state_ = st;
  return size;
}

bool FrameDecoder::finish(const State& s) {
  if (!s.started) return false;  // back-to-back delimiters: an empty frame is no error
  const bool cut = s.block_remaining != 0;
  const bool overflow = s.overflow;
  const std::size_t size = s.size;
  const bool crc_ok = s.crc == 0;
  if (cut) {
    saturating_add(counters_.cobs_errors);
    return false;
  }
  if (overflow || size < kHeaderSize + kCrcSize) {
    saturating_add(counters_.length_errors);
    return false;
  }
  const std::size_t covered = size - kCrcSize;
  if (!crc_ok) {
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
