#include "vfvision/calibrate.hpp"

#include <algorithm>
#include <cmath>

namespace vfvision {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double luma(const cv::Mat& f, int row, int col) {
  if (f.type() == CV_8UC1) return f.at<std::uint8_t>(row, col);
  const cv::Vec3b& p = f.at<cv::Vec3b>(row, col);
  return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2];
}

// The sub-pixel positions of the edges (extrema of |gradient| above the
// threshold) along a profile.
std::vector<double> edges(const std::vector<double>& v, double min_gradient) {
  std::vector<double> g(v.size(), 0.0), out;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) g[k] = 0.5 * (v[k + 1] - v[k - 1]);
  for (std::size_t k = 2; k + 2 < v.size(); ++k) {
    const double a = std::fabs(g[k - 1]), b = std::fabs(g[k]), c = std::fabs(g[k + 1]);
    if (b < min_gradient || b < a || b <= c) continue;
    const double den = a - 2 * b + c;
    out.push_back(static_cast<double>(k) + (den < 0 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0));
  }
  return out;
}

}  // namespace

double median_half_width_px(const std::vector<LineEstimate>& estimates) {
  std::vector<double> w;
  for (const LineEstimate& e : estimates)
    if (e.found) w.push_back(e.half_width_px);
  return median(w);
}

double checkerboard_square_px(const cv::Mat& frame, double min_edge_gradient) {
  if (frame.empty() || (frame.type() != CV_8UC1 && frame.type() != CV_8UC3)) return 0;
  std::vector<double> spacings[2];
  for (int axis = 0; axis < 2; ++axis) {
    const int lines = axis == 0 ? frame.rows : frame.cols;
    const int length = axis == 0 ? frame.cols : frame.rows;
    for (int offset = -3; offset <= 3; ++offset) {
      const int l = lines / 2 + offset * std::max(1, lines / 20);
      if (l < 0 || l >= lines) continue;
      std::vector<double> v(static_cast<std::size_t>(length));
      for (int k = 0; k < length; ++k) v[static_cast<std::size_t>(k)] = axis == 0 ? luma(frame, l, k) : luma(frame, k, l);
      const std::vector<double> e = edges(v, min_edge_gradient);
      for (std::size_t i = 1; i < e.size(); ++i) spacings[axis].push_back(e[i] - e[i - 1]);
    }
  }
  if (spacings[0].size() < 2 || spacings[1].size() < 2) return 0;
  return 0.5 * (median(spacings[0]) + median(spacings[1]));
}

}  // namespace vfvision
