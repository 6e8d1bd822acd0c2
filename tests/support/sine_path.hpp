#pragma once
// The paper's macro path (III-C): one period of a sine of 35 mm amplitude and
// 70 mm wavelength, as a polyline of `vertices` points in the z = 0 plane.
#include "vf/path.hpp"

#include <cmath>

namespace vf_test {

template <std::size_t N>
void sine_path(vf::PathBuffer<N>& path, std::size_t vertices) {
  path.clear();
  for (std::size_t i = 0; i < vertices; ++i) {
    const float x = 0.07F * static_cast<float>(i) / static_cast<float>(vertices - 1);
    (void)path.append(vf::Vec3(x, 0.035F * std::sin(6.2831853F * x / 0.07F), 0));
  }
}

}  // namespace vf_test
