#pragma once
// Counters that stop at their maximum instead of wrapping: a wrapped error
// counter would silently read as "few errors".
#include <cstdint>
#include <limits>

namespace vf {

inline void saturating_add(std::uint32_t& counter, std::uint32_t amount = 1) {
  const std::uint32_t room = std::numeric_limits<std::uint32_t>::max() - counter;
  counter = amount > room ? std::numeric_limits<std::uint32_t>::max() : counter + amount;
}

}  // namespace vf
