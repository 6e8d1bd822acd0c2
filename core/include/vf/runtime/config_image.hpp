#pragma once
// The controller's whole configuration as a byte image: every field of
// ControllerConfig, little-endian, in one fixed order (config_image.cpp has
// the one field list). The HIL world sends it to the firmware (HilConfigImage),
// so that the firmware runs with exactly the configuration the simulator's
// in-process runtime has, down to the last bit of every float.
#include "vf/runtime/controller.hpp"

namespace vf::runtime {

constexpr std::uint8_t kConfigImageVersion = 2;
// Larger than any image (a test checks the real size against it).
constexpr std::size_t kMaxConfigImage = 4096;

// Returns the image size, or 0 when `capacity` is too small.
std::size_t encode_config(const ControllerConfig& config, std::uint8_t* out, std::size_t capacity);

// False when the image is not exactly one configuration of this version: a
// wrong version byte or size, or an enum or bool byte out of its range. The
// values themselves are checked by Controller::configure.
bool decode_config(const std::uint8_t* data, std::size_t size, ControllerConfig& config);

}  // namespace vf::runtime
