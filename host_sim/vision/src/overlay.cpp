#include "vfvision/overlay.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <vector>

namespace vfvision {

namespace {

constexpr int kShift = 4;  // sub-pixel drawing, 1/16 px
constexpr double kScale = 16.0;

cv::Point at(const ImageGeometry& g, const Vec2& plane) {
  const Vec2 p = g.to_pixel(plane) * kScale;
  return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

cv::Mat draw_overlay(const cv::Mat& frame, const LineEstimate& e, const ImageGeometry& g) {
  cv::Mat out;
  if (frame.type() == CV_8UC1) cv::cvtColor(frame, out, cv::COLOR_GRAY2BGR);
  else out = frame.clone();
  const cv::Scalar mark(255, 128, 0), centres(0, 200, 255), curve(0, 200, 0), point(0, 0, 255);
  // The tool mark: a cross at the mark (image plane origin).
  const int arm = static_cast<int>(8 * kScale);
  const cv::Point m = at(g, Vec2::Zero());
  cv::line(out, m - cv::Point(arm, 0), m + cv::Point(arm, 0), mark, 1, cv::LINE_AA, kShift);
  cv::line(out, m - cv::Point(0, arm), m + cv::Point(0, arm), mark, 1, cv::LINE_AA, kShift);
  for (const Vec2& c : e.centres_px) cv::circle(out, at(g, c), static_cast<int>(1.5 * kScale), centres, 1, cv::LINE_AA, kShift);
  std::vector<cv::Point> poly;
  for (const Vec2& c : e.curve_px) poly.push_back(at(g, c));
  if (poly.size() >= 2)
    cv::polylines(out, poly, false, e.found ? curve : cv::Scalar(128, 128, 128), 1, cv::LINE_AA, kShift);
  char text[96];
  if (e.found) {
    cv::line(out, m, at(g, e.point_px), point, 1, cv::LINE_AA, kShift);
    cv::circle(out, at(g, e.point_px), static_cast<int>(2 * kScale), point, 1, cv::LINE_AA, kShift);
    cv::line(out, at(g, e.left_edge_px), at(g, e.right_edge_px), point, 1, cv::LINE_AA, kShift);
    cv::arrowedLine(out, at(g, e.point_px), at(g, e.point_px + 20 * e.tangent), point, 1, cv::LINE_AA, kShift, 0.3);
    std::snprintf(text, sizeof text, "conf %.2f  d %.2f px  w/2 %.2f px%s", e.confidence, e.point_px.norm(),
                  e.half_width_px, e.acquired ? "  acquired" : "");
  } else {
    std::snprintf(text, sizeof text, "no measurement (conf %.2f)", e.confidence);
  }
  cv::putText(out, text, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, text, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

namespace {

// An image-sequence pattern: one field %d or %0Nd between a prefix and a
// suffix. False when `file` is not one.
bool sequence_pattern(const std::string& file, std::string* prefix, int* width, std::string* suffix) {
  const std::size_t pct = file.find('%');
  if (pct == std::string::npos || file.find('%', pct + 1) != std::string::npos) return false;
  std::size_t k = pct + 1;
  int w = 0;
  while (k < file.size() && file[k] >= '0' && file[k] <= '9' && w < 100) w = 10 * w + (file[k++] - '0');
  if (k >= file.size() || file[k] != 'd' || w >= 100) return false;
  *prefix = file.substr(0, pct);
  *width = w;
  *suffix = file.substr(k + 1);
  return true;
}

}  // namespace

std::string Recorder::check_name(const std::string& file) {
  if (ends_with(file, ".avi")) return "";
  std::string prefix, suffix;
  int width = 0;
  if (sequence_pattern(file, &prefix, &width, &suffix) &&
      (ends_with(suffix, ".png") || ends_with(suffix, ".jpg") || ends_with(suffix, ".bmp")))
    return "";
  return "--record " + file + ": give a .avi file (Motion-JPEG) or an image pattern with one %d or %0Nd field "
         "ending .png, .jpg or .bmp (frame_%04d.png)";
}

bool Recorder::write(const cv::Mat& bgr, double frame_rate_hz, std::string* error) {
  if (ends_with(file_, ".avi")) {
    if (!video_.isOpened() &&
        !video_.open(file_, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), frame_rate_hz,
                     bgr.size(), true)) {
      *error = "cannot open " + file_ + " for writing";
      return false;
    }
    video_.write(bgr);
  } else {
    std::string prefix, suffix;
    int width = 0;
    if (!sequence_pattern(file_, &prefix, &width, &suffix)) {
      *error = check_name(file_);
      return false;
    }
    std::string number = std::to_string(frames_);
    if (static_cast<int>(number.size()) < width) number.insert(0, static_cast<std::size_t>(width) - number.size(), '0');
    const std::string name = prefix + number + suffix;
    if (!cv::imwrite(name, bgr)) {
      *error = "cannot write " + name;
      return false;
    }
  }
  ++frames_;
  return true;
}

}  // namespace vfvision
