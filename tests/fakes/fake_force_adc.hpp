#pragma once
// Test double of vf::hal::ForceAdc: the test scripts the raw codes.
#include "vf/hal/force_adc.hpp"

namespace vf_test {

class FakeForceAdc final : public vf::hal::ForceAdc {
 public:
  explicit FakeForceAdc(std::uint8_t channels = 6) : channels_(channels) {}

  std::uint8_t read(std::int32_t (&codes)[vf::hal::kMaxForceChannels]) override {
    for (std::size_t i = 0; i < vf::hal::kMaxForceChannels; ++i) codes[i] = codes_[i];
    ++reads_;
    return status_;
  }
  std::uint8_t channel_count() const override { return channels_; }

  void set_code(std::size_t channel, std::int32_t code) { codes_[channel] = code; }
  void set_status(std::uint8_t status) { status_ = status; }
  std::size_t reads() const { return reads_; }

 private:
  std::uint8_t channels_;
  std::int32_t codes_[vf::hal::kMaxForceChannels] = {};
  std::uint8_t status_ = vf::hal::kForceOk;
  std::size_t reads_ = 0;
};

}  // namespace vf_test
