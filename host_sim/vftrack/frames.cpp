#include "frames.hpp"

#include "vfvision/calibrate.hpp"
#include "vfvision/line_tracker.hpp"
#include "vfvision/overlay.hpp"

#include <vf/protocol/messages.hpp>

#include <opencv2/videoio.hpp>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace vftrack {

namespace {

namespace proto = vf::protocol;

struct Calibration {
  enum class Kind { None, Line, Checkerboard } kind = Kind::None;
  double size_m = 0;
};

// "line:WIDTH_M" or "checkerboard:SQUARE_M"; throws with what is wrong.
Calibration parse_calibration(const std::string& spec) {
  Calibration c;
  if (spec.empty()) return c;
  const std::size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  if (kind == "line") c.kind = Calibration::Kind::Line;
  else if (kind == "checkerboard") c.kind = Calibration::Kind::Checkerboard;
  else throw std::invalid_argument("--calibrate " + spec + ": give line:WIDTH_M or checkerboard:SQUARE_M");
  const std::string number = colon == std::string::npos ? "" : spec.substr(colon + 1);
  std::size_t used = 0;
  try {
    c.size_m = std::stod(number, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (number.empty() || used != number.size() || !std::isfinite(c.size_m) || c.size_m <= 0 || c.size_m > 1)
    throw std::invalid_argument("--calibrate " + spec + ": the size must be a number of metres in (0, 1]");
  return c;
}

cv::VideoCapture open_source(const FrameOptions& o, std::string* what) {
  cv::VideoCapture cap;
  if (!o.camera.empty()) {
    *what = o.camera;
    cap.open(o.camera, cv::CAP_V4L2);
  } else if (!o.images.empty()) {
    *what = o.images;
    cap.open(o.images, cv::CAP_IMAGES);
  } else {
    *what = o.video;
    cap.open(o.video, cv::CAP_ANY);
  }
  return cap;
}

}  // namespace

std::string check_frame_options(const FrameOptions& o) {
  const int sources = (o.video.empty() ? 0 : 1) + (o.images.empty() ? 0 : 1) + (o.camera.empty() ? 0 : 1);
  if (sources != 1) return "give one image source: --video FILE, --images PATTERN or --camera DEVICE";
  if (!o.record.empty()) {
    const std::string problem = vfvision::Recorder::check_name(o.record);
    if (!problem.empty()) return problem;
  }
  try {
    (void)parse_calibration(o.calibrate);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

int track_frames(vflink::Link* link, const FrameOptions& o) {
  const Calibration calibration = parse_calibration(o.calibrate);
  std::string what;
  cv::VideoCapture cap = open_source(o, &what);
  if (!cap.isOpened()) {
    std::fprintf(stderr, "vftrack: cannot open the image source %s\n", what.c_str());
    return 2;
  }
  double rate_hz = cap.get(cv::CAP_PROP_FPS);
  if (!(rate_hz > 0 && rate_hz < 10000)) rate_hz = 30;
  vfvision::TrackerParams tp;
  tp.expected_half_width_px = 0.5 * o.line_width_px;
  vfvision::LineTracker tracker(tp);
  vfvision::Recorder recorder(o.record);
  std::vector<vfvision::LineEstimate> seen;
  std::vector<double> squares_px;
  const auto t0 = std::chrono::steady_clock::now();
  long frames = 0, sent = 0;
  cv::Mat frame;
  if (link == nullptr && calibration.kind == Calibration::Kind::None)
    std::printf("capture_time_s,sequence,frame,point_x,point_y,point_z,tangent_x,tangent_y,tangent_z,half_width\n");
  while ((o.frames == 0 || frames < o.frames) && cap.read(frame) && !frame.empty()) {
    const double t_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto sequence = static_cast<std::uint32_t>(frames++);
    if (frame.type() != CV_8UC3 && frame.type() != CV_8UC1) {
      std::fprintf(stderr, "vftrack: frame %u of %s is not 8-bit grey or colour\n", sequence, what.c_str());
      return 1;
    }
    vfvision::ImageGeometry g;
    g.width_px = frame.cols;
    g.height_px = frame.rows;
    if (calibration.kind == Calibration::Kind::Checkerboard) {
      const double square = vfvision::checkerboard_square_px(frame, tp.min_edge_gradient);
      if (square > 0) squares_px.push_back(square);
    }
    const vfvision::LineEstimate e = tracker.track(frame, g);
    if (calibration.kind == Calibration::Kind::Line) seen.push_back(e);
    if (!o.record.empty()) {
      std::string error;
      if (!recorder.write(vfvision::draw_overlay(frame, e, g), rate_hz, &error)) {
        std::fprintf(stderr, "vftrack: --record: %s\n", error.c_str());
        return 1;
      }
    }
    if (!e.found || calibration.kind != Calibration::Kind::None) continue;
    // The pixels frame: image plane relative to the mark (the image centre),
    // x right, y up; the controller converts with its CameraCalibration.
    proto::TrackerMeasurement w;
    w.sequence = sequence;
    w.capture_time_us = static_cast<std::uint64_t>(std::llround(t_s * 1e6));
    w.frame = static_cast<std::uint8_t>(proto::MeasurementFrame::Pixels);
    w.point[0] = static_cast<float>(e.point_px.x());
    w.point[1] = static_cast<float>(e.point_px.y());
    w.tangent[0] = static_cast<float>(e.tangent.x());
    w.tangent[1] = static_cast<float>(e.tangent.y());
    w.flags = proto::kHasHalfWidth;
    w.half_width = static_cast<float>(e.half_width_px);
    if (link != nullptr) {
      if (!link->send(w)) {
        std::fprintf(stderr, "vftrack: cannot write to the link\n");
        return 1;
      }
      (void)link->receive(0);  // drain the controller's telemetry so its writes never block
    } else {
      std::printf("%.6f,%u,pixels,%.4f,%.4f,0,%.6f,%.6f,0,%.4f\n", t_s, sequence, e.point_px.x(), e.point_px.y(),
                  e.tangent.x(), e.tangent.y(), e.half_width_px);
    }
    ++sent;
  }
  std::fflush(stdout);
  if (calibration.kind == Calibration::Kind::Line) {
    const double half_width = vfvision::median_half_width_px(seen);
    if (half_width <= 0) {
      std::fprintf(stderr, "vftrack: --calibrate: no line found in %ld frames of %s\n", frames, what.c_str());
      return 1;
    }
    std::printf("pixel_footprint_m = %.6g   # the %.6g m line is %.3f px wide (median of %ld frames)\n",
                calibration.size_m / (2 * half_width), calibration.size_m, 2 * half_width, frames);
    return 0;
  }
  if (calibration.kind == Calibration::Kind::Checkerboard) {
    if (squares_px.empty()) {
      std::fprintf(stderr, "vftrack: --calibrate: no checkerboard found in %ld frames of %s\n", frames, what.c_str());
      return 1;
    }
    std::sort(squares_px.begin(), squares_px.end());
    const double square = squares_px[squares_px.size() / 2];
    std::printf("pixel_footprint_m = %.6g   # a %.6g m square is %.3f px (median of %zu frames)\n",
                calibration.size_m / square, calibration.size_m, square, squares_px.size());
    return 0;
  }
  if (!o.quiet) std::fprintf(stderr, "vftrack: %ld frames of %s, %ld measurements\n", frames, what.c_str(), sent);
  return 0;
}

}  // namespace vftrack
