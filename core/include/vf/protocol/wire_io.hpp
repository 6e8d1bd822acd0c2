#pragma once
// Little-endian field I/O over a byte buffer: integers LE, float as IEEE-754
// binary32 LE. One field list serves both directions (the Writer takes const
// fields, the Reader fills them), so a message, and the controller's
// configuration image (vf/link/config_image.hpp), is described once.
#include <cstddef>
#include <cstdint>

namespace vf::protocol {

// Writes fields; fails (and stops writing) past `capacity`.
class WireWriter {
 public:
  WireWriter(std::uint8_t* out, std::size_t capacity) : out_(out), capacity_(capacity) {}
  // The primitives are out of line (wire_io.cpp): inlined into every field
  // of every message they made the protocol 15.6 kB of Cortex-M4 code, out
  // of line 6.4 kB, for a few calls per field.
  void u8(const std::uint8_t& v);
  void u16(const std::uint16_t& v);
  void u32(const std::uint32_t& v);
  void u64(const std::uint64_t& v);
  void i32(const std::int32_t& v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(const float& v);
  template <std::size_t N>
  void f32s(const float (&v)[N]) {
    for (const float& x : v) f32(x);
  }
  void bytes(const std::uint8_t* data, std::size_t size);
  // A count of the entries that follow; more than `max` is a caller bug.
  std::size_t count(const std::uint8_t& n, std::size_t max);
  void fail() { ok_ = false; }
  bool ok() const { return ok_; }
  std::size_t size() const { return size_; }

 private:
  void put(std::uint8_t b);
  bool room(std::size_t n);
  std::uint8_t* out_;
  std::size_t capacity_;
  std::size_t size_ = 0;
  bool ok_ = true;
};

// Reads the same fields; reading past the end fails and yields zeros.
class WireReader {
 public:
  WireReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  void u8(std::uint8_t& v) { v = get(); }
  void u16(std::uint16_t& v);
  void u32(std::uint32_t& v);
  void u64(std::uint64_t& v);
  void i32(std::int32_t& v);
  void f32(float& v);
  template <std::size_t N>
  void f32s(float (&v)[N]) {
    for (float& x : v) f32(x);
  }
  void bytes(std::uint8_t* data, std::size_t size);
  std::size_t count(std::uint8_t& n, std::size_t max);
  void fail() { ok_ = false; }
  bool ok() const { return ok_; }
  bool at_end() const { return pos_ == size_; }

 private:
  std::uint8_t get();
  const std::uint8_t* field(std::size_t n);
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace vf::protocol
