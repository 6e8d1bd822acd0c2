#pragma once
// One tracker measurement as the controller takes it: where the tracker saw
// the path, in which frame, and when. The host link makes it from the wire's
// TrackerMeasurement; the vision detector judges it; VisionInput converts it
// to the base frame.
#include "vf/types.hpp"

namespace vf {

enum class SampleFrame : std::uint8_t {
  Base = 0,     // point in m, tangent in the base frame
  Pixels = 1,   // point in px and tangent in the image plane (z unused)
  Unknown = 2,  // a frame this node does not know: refused
};

struct VisionSample {
  std::uint32_t sequence = 0;         // the tracker's frame counter
  std::uint64_t capture_time_us = 0;  // the tracker's clock
  SampleFrame frame = SampleFrame::Base;
  Vec3 point = Vec3::Zero();    // the closest path point
  Vec3 tangent = Vec3::Zero();  // the unit tangent there
  bool has_half_width = false;
  Real half_width = 0;          // tube half-width, m or px
};

}  // namespace vf
