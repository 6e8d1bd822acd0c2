#include "vf/protocol/wire_io.hpp"

#include <cstring>

namespace vf::protocol {

void WireWriter::put(std::uint8_t b) {
  if (room(1)) out_[size_++] = b;
}

void WireWriter::u8(const std::uint8_t& v) { put(v); }

// A field that fits is stored with one bounds check; one that does not is
// not written, and fails the writer.
bool WireWriter::room(std::size_t n) {
  if (capacity_ - size_ >= n) return true;
  ok_ = false;
  return false;
}

void WireWriter::u16(const std::uint16_t& v) {
  if (!room(2)) return;
  std::uint8_t* p = out_ + size_;
  p[0] = static_cast<std::uint8_t>(v & 0xFFU);
  p[1] = static_cast<std::uint8_t>(v >> 8);
  size_ += 2;
}

void WireWriter::u32(const std::uint32_t& v) {
  if (!room(4)) return;
  std::uint8_t* p = out_ + size_;
  p[0] = static_cast<std::uint8_t>(v & 0xFFU);
  p[1] = static_cast<std::uint8_t>((v >> 8) & 0xFFU);
  p[2] = static_cast<std::uint8_t>((v >> 16) & 0xFFU);
  p[3] = static_cast<std::uint8_t>(v >> 24);
  size_ += 4;
}

void WireWriter::u64(const std::uint64_t& v) {
  u32(static_cast<std::uint32_t>(v & 0xFFFFFFFFU));
  u32(static_cast<std::uint32_t>(v >> 32));
}

void WireWriter::f32(const float& v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  u32(bits);
}

void WireWriter::bytes(const std::uint8_t* data, std::size_t size) {
  // bound: kMaxPayload (the writer's buffer)
  for (std::size_t i = 0; i < size; ++i) put(data[i]);
}

std::size_t WireWriter::count(const std::uint8_t& n, std::size_t max) {
  if (n > max) ok_ = false;
  u8(n);
  return ok_ ? n : 0;
}

std::uint8_t WireReader::get() {
  const std::uint8_t* p = field(1);
  return p == nullptr ? std::uint8_t{0} : *p;
}

// The field's bytes when they are all there (one bounds check), or null:
// the reader fails and is at its end, so every later field reads as zero.
const std::uint8_t* WireReader::field(std::size_t n) {
  if (size_ - pos_ >= n) {
    const std::uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  ok_ = false;
  pos_ = size_;
  return nullptr;
}

void WireReader::u16(std::uint16_t& v) {
  const std::uint8_t* p = field(2);
  v = p == nullptr ? std::uint16_t{0} : static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

namespace {
std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
}  // namespace

void WireReader::u32(std::uint32_t& v) {
  const std::uint8_t* p = field(4);
  v = p == nullptr ? 0 : le32(p);
}

void WireReader::u64(std::uint64_t& v) {
  const std::uint8_t* p = field(8);
  v = p == nullptr ? 0 : static_cast<std::uint64_t>(le32(p)) | (static_cast<std::uint64_t>(le32(p + 4)) << 32);
}

void WireReader::i32(std::int32_t& v) {
  std::uint32_t bits = 0;
  u32(bits);
  v = static_cast<std::int32_t>(bits);  // two's complement (C++20 guarantees; every target does)
}

void WireReader::f32(float& v) {
  const std::uint8_t* p = field(4);
  const std::uint32_t bits = p == nullptr ? 0 : le32(p);
  std::memcpy(&v, &bits, sizeof v);
}

void WireReader::bytes(std::uint8_t* data, std::size_t size) {
  // bound: kMaxPayload (the reader's buffer)
  for (std::size_t i = 0; i < size; ++i) data[i] = get();
}

std::size_t WireReader::count(std::uint8_t& n, std::size_t max) {
  n = get();
  if (n > max) ok_ = false;
  return ok_ ? n : 0;
}

}  // namespace vf::protocol
