#pragma once
// Test double of vf::hal::Clock: time moves only when the test says so.
#include "vf/hal/clock.hpp"

namespace vf_test {

class FakeClock final : public vf::hal::Clock {
 public:
  std::uint64_t now_us() const override { return now_us_; }
  void set_us(std::uint64_t t) { now_us_ = t; }
  void advance_us(std::uint64_t dt) { now_us_ += dt; }

 private:
  std::uint64_t now_us_ = 0;
};

}  // namespace vf_test
