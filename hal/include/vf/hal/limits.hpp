#pragma once
// Sizes shared by every device interface. The paper's robot is a Cartesian
// stage, so joint space is Cartesian space: three axes.
#include <cstddef>
#include <cstdint>

namespace vf::hal {

constexpr std::size_t kAxisCount = 3;
// An ATI-style transducer has 6 strain-gauge channels; some add temperature
// or redundant gauges, so the calibration matrix is 6 x N with N up to 8.
constexpr std::size_t kMaxForceChannels = 8;

}  // namespace vf::hal
