#include "vf/protocol/wire_io.hpp"

#include <cstring>

namespace vf::protocol {

void WireWriter::put(std::uint8_t b) {
  if (size_ < capacity_) {
    out_[size_++] = b;
  } else {
    ok_ = false;
  }
}

void WireWriter::u8(const std::uint8_t& v) { put(v); }

void WireWriter::u16(const std::uint16_t& v) {
  put(static_cast<std::uint8_t>(v & 0xFFU));
  put(static_cast<std::uint8_t>(v >> 8));
}

void WireWriter::u32(const std::uint32_t& v) {
  for (int shift = 0; shift < 32; shift += 8) put(static_cast<std::uint8_t>((v >> shift) & 0xFFU));
}

void WireWriter::u64(const std::uint64_t& v) {
  for (int shift = 0; shift < 64; shift += 8) put(static_cast<std::uint8_t>((v >> shift) & 0xFFU));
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
  if (pos_ < size_) return data_[pos_++];
  ok_ = false;
  return 0;
}

void WireReader::u16(std::uint16_t& v) {
  const std::uint8_t lo = get();
  const std::uint8_t hi = get();
  v = static_cast<std::uint16_t>(lo | (hi << 8));
}

void WireReader::u32(std::uint32_t& v) {
  v = 0;
  for (int shift = 0; shift < 32; shift += 8) v |= static_cast<std::uint32_t>(get()) << shift;
}

void WireReader::u64(std::uint64_t& v) {
  v = 0;
  for (int shift = 0; shift < 64; shift += 8) v |= static_cast<std::uint64_t>(get()) << shift;
}

void WireReader::i32(std::int32_t& v) {
  std::uint32_t bits = 0;
  u32(bits);
  v = static_cast<std::int32_t>(bits);  // two's complement (C++20 guarantees; every target does)
}

void WireReader::f32(float& v) {
  std::uint32_t bits = 0;
  u32(bits);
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
