#pragma once
// Test double of vf::hal::Watchdog: counts kicks; the reset cause is scripted.
#include "vf/hal/watchdog.hpp"

#include <cstddef>

namespace vf_test {

class FakeWatchdog final : public vf::hal::Watchdog {
 public:
  explicit FakeWatchdog(bool caused_reset = false) : caused_reset_(caused_reset) {}
  void kick() override { ++kicks_; }
  bool caused_last_reset() const override { return caused_reset_; }
  std::size_t kicks() const { return kicks_; }

 private:
  bool caused_reset_;
  std::size_t kicks_ = 0;
};

}  // namespace vf_test
