#pragma once
// Little-endian field I/O over a byte buffer: integers LE, float as IEEE-754
// binary32 LE. One field list serves both directions (the Writer takes const
// fields, the Reader fills them), so a message, and the controller's
// configuration image (vf/link/config_image.hpp), is described once.
#include <cstddef>
#include <cstdint>
#include <cstring>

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

// A fixed-size message's fields, inline and without a bounds check each: for
// a buffer the caller has checked to hold the message's whole size (which
// WireSize computes from the same field list at compile time). The link's
// frequent messages (tracker measurements in, telemetry out) are all of
// fixed size, and an out-of-line call with a bounds check per field was
// most of their cost.
inline void store_le32(std::uint8_t* p, std::uint32_t v) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  std::memcpy(p, &v, sizeof v);
#else
  p[0] = static_cast<std::uint8_t>(v & 0xFFU);
  p[1] = static_cast<std::uint8_t>((v >> 8) & 0xFFU);
  p[2] = static_cast<std::uint8_t>((v >> 16) & 0xFFU);
  p[3] = static_cast<std::uint8_t>(v >> 24);
#endif
}
inline std::uint32_t load_le32(const std::uint8_t* p) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  std::uint32_t v = 0;
  std::memcpy(&v, p, sizeof v);
  return v;
#else
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
#endif
}

class FixedWireWriter {
 public:
  explicit FixedWireWriter(std::uint8_t* out) : out_(out) {}
  void u8(const std::uint8_t& v) { out_[size_++] = v; }
  void u16(const std::uint16_t& v) {
    out_[size_] = static_cast<std::uint8_t>(v & 0xFFU);
    out_[size_ + 1] = static_cast<std::uint8_t>(v >> 8);
    size_ += 2;
  }
  void u32(const std::uint32_t& v) {
    store_le32(out_ + size_, v);
    size_ += 4;
  }
  void u64(const std::uint64_t& v) {
    u32(static_cast<std::uint32_t>(v & 0xFFFFFFFFU));
    u32(static_cast<std::uint32_t>(v >> 32));
  }
  void i32(const std::int32_t& v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(const float& v) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    u32(bits);
  }
  template <std::size_t N>
  void f32s(const float (&v)[N]) {
    for (const float& x : v) f32(x);
  }
  void bytes(const std::uint8_t* data, std::size_t size) {
    std::memcpy(out_ + size_, data, size);
    size_ += size;
  }
  std::size_t size() const { return size_; }

 private:
  std::uint8_t* out_;
  std::size_t size_ = 0;
};

class FixedWireReader {
 public:
  explicit FixedWireReader(const std::uint8_t* data) : data_(data) {}
  void u8(std::uint8_t& v) { v = data_[pos_++]; }
  void u16(std::uint16_t& v) {
    v = static_cast<std::uint16_t>(data_[pos_] | (data_[pos_ + 1] << 8));
    pos_ += 2;
  }
  void u32(std::uint32_t& v) {
    v = load_le32(data_ + pos_);
    pos_ += 4;
  }
  void u64(std::uint64_t& v) {
    v = static_cast<std::uint64_t>(load_le32(data_ + pos_)) | (static_cast<std::uint64_t>(load_le32(data_ + pos_ + 4)) << 32);
    pos_ += 8;
  }
  void i32(std::int32_t& v) {
    std::uint32_t bits = 0;
    u32(bits);
    v = static_cast<std::int32_t>(bits);  // two's complement
  }
  void f32(float& v) {
    std::uint32_t bits = 0;
    u32(bits);
    std::memcpy(&v, &bits, sizeof v);
  }
  template <std::size_t N>
  void f32s(float (&v)[N]) {
    for (float& x : v) f32(x);
  }
  void bytes(std::uint8_t* data, std::size_t size) {
    std::memcpy(data, data_ + pos_, size);
    pos_ += size;
  }

 private:
  const std::uint8_t* data_;
  std::size_t pos_ = 0;
};

// Counts a field list's bytes, at compile time.
class WireSize {
 public:
  template <class T>
  constexpr void u8(const T&) { size_ += 1; }
  template <class T>
  constexpr void u16(const T&) { size_ += 2; }
  template <class T>
  constexpr void u32(const T&) { size_ += 4; }
  template <class T>
  constexpr void u64(const T&) { size_ += 8; }
  template <class T>
  constexpr void i32(const T&) { size_ += 4; }
  template <class T>
  constexpr void f32(const T&) { size_ += 4; }
  template <class T, std::size_t N>
  constexpr void f32s(const T (&)[N]) { size_ += 4 * N; }
  template <class T>
  constexpr void bytes(const T*, std::size_t size) { size_ += size; }
  constexpr std::size_t size() const { return size_; }

 private:
  std::size_t size_ = 0;
};

}  // namespace vf::protocol
