#pragma once
// What the tracker saw, for a person to watch (vftrack --record): the frame
// with the tool mark, the profiles' line centres, the fitted curve, the
// tracked point, its edges and tangent, and the confidence drawn over it.
#include "vfvision/line_tracker.hpp"

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <string>

namespace vfvision {

// A BGR copy of `frame` with `estimate` drawn over it.
cv::Mat draw_overlay(const cv::Mat& frame, const LineEstimate& estimate, const ImageGeometry& geometry);

// Writes frames to FILE: "*.avi" is a Motion-JPEG video; a name with a
// printf field (frame_%04d.png) is one image per frame.
class Recorder {
 public:
  // "" when FILE is a name it can write, else why not (nothing is opened).
  static std::string check_name(const std::string& file);
  // Opens on the first frame (its size); false with *error on a failure.
  bool write(const cv::Mat& bgr, double frame_rate_hz, std::string* error);
  int frames() const { return frames_; }

 private:
  std::string file_;
  cv::VideoWriter video_;
  int frames_ = 0;

 public:
  explicit Recorder(std::string file) : file_(std::move(file)) {}
};

}  // namespace vfvision
