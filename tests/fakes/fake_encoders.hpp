#pragma once
// Test double of vf::hal::Encoders: the test scripts the raw counters.
#include "vf/hal/encoders.hpp"

namespace vf_test {

class FakeEncoders final : public vf::hal::Encoders {
 public:
  explicit FakeEncoders(std::uint8_t bits = 32) : bits_(bits) {}

  std::uint8_t read(std::uint32_t (&counts)[vf::hal::kAxisCount]) override {
    for (std::size_t i = 0; i < vf::hal::kAxisCount; ++i) counts[i] = counts_[i] & mask();
    ++reads_;
    return status_;
  }
  std::uint8_t counter_bits() const override { return bits_; }

  void set_count(std::size_t axis, std::uint32_t raw) { counts_[axis] = raw; }
  // Moves an axis by `delta` counts, wrapping like the hardware counter.
  void advance(std::size_t axis, std::int32_t delta) {
    counts_[axis] = (counts_[axis] + static_cast<std::uint32_t>(delta)) & mask();
  }
  void set_status(std::uint8_t status) { status_ = status; }
  std::size_t reads() const { return reads_; }

 private:
  std::uint32_t mask() const { return bits_ >= 32 ? 0xFFFFFFFFU : ((1U << bits_) - 1U); }

  std::uint8_t bits_;
  std::uint32_t counts_[vf::hal::kAxisCount] = {};
  std::uint8_t status_ = vf::hal::kEncoderOk;
  std::size_t reads_ = 0;
};

}  // namespace vf_test
