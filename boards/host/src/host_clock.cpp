#include "vf/board/host/host_clock.hpp"

#include <ctime>

namespace vf::board::host {

std::uint64_t MonotonicClock::now_us() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000U + static_cast<std::uint64_t>(ts.tv_nsec) / 1000U;
}

}  // namespace vf::board::host
