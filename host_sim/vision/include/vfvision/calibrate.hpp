#pragma once
// The camera's pixel footprint (m per px on the task plane), from what it
// sees (vftrack --calibrate, docs/vftrack.md "Calibration"): a printed line
// of known width, or a checkerboard of known square size.
#include "vfvision/line_tracker.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace vfvision {

// The median tracked half-width of the frames that found the line, px; 0
// when none did.
double median_half_width_px(const std::vector<LineEstimate>& estimates);

// The size of a checkerboard's square in px, from the spacing of the
// edges crossed by rows and columns near the image centre (the board's
// squares roughly along the image axes, within about 10 degrees, whose
// cosine error is then under 1.5 %); 0 when fewer than three edges are
// found along each axis.
double checkerboard_square_px(const cv::Mat& frame, double min_edge_gradient);

}  // namespace vfvision
