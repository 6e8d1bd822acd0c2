// vftrack with images (docs/vftrack.md, "Images"): the image camera's frames
// recorded while the mark walks a path, the same frames tracked again as an
// image sequence, the pixel footprint calibrated from the printed line in
// them, the frames of a video and of an image sequence tracked against the
// truth they were rendered with, and the usage errors of the image options. Runs the vftrack
// executable; no controller (DEVICE none).
#include "vfvision/render.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace {

struct Result {
  int code = -1;
  std::string out;
};

// Runs vftrack with `args` (its stderr to the test's), collecting stdout.
Result vftrack(const std::string& args) {
  Result r;
  const std::string cmd = std::string(VFTRACK_EXE) + " " + args;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream in(s);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) v.push_back(line);
  return v;
}

// point_x, point_y and half_width of a replay-log line.
void fields(const std::string& line, double* x, double* y, double* half_width) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  *x = cells.size() > 3 ? std::atof(cells[3].c_str()) : 1e9;
  *y = cells.size() > 4 ? std::atof(cells[4].c_str()) : 1e9;
  *half_width = cells.size() > 9 ? std::atof(cells[9].c_str()) : 0;
}

// Frames of a line 0.54 mm wide at 0.066 mm/px (half-width 4.09 px), at 30
// degrees, frame k passing 0.3 k - 1 px to the left of the mark; as PNGs
// (a pattern) or a Motion-JPEG .avi.
constexpr double kHalfWidth_px = 0.5 * 0.54 / 0.066;
const Eigen::Vector2d kDirection(std::cos(0.5236), std::sin(0.5236));
Eigen::Vector2d offset_of(int k) { return (0.3 * k - 1.0) * Eigen::Vector2d(-kDirection.y(), kDirection.x()); }

void write_frames(const std::string& file, int count) {
  vfvision::ImageGeometry g;
  vfvision::RenderParams look;
  vfvision::Renderer renderer(look, g);
  cv::VideoWriter video;
  if (file.size() > 4 && file.substr(file.size() - 4) == ".avi")
    video.open(file, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(640, 480));
  cv::Mat frame;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d c = offset_of(k);
    renderer.render({c - 1000 * kDirection, c + 1000 * kDirection}, kHalfWidth_px, static_cast<std::uint64_t>(k + 1),
                    &frame);
    if (video.isOpened()) {
      video.write(frame);
    } else {
      char name[512];
      std::snprintf(name, sizeof name, file.c_str(), k);
      cv::imwrite(name, frame);
    }
  }
}

// Every frame's measurement is the foot of the perpendicular from the mark
// (the image centre) on frame k's line, within `tolerance_px`, with its
// half-width.
void check_against_truth(const std::vector<std::string>& csv, int count, double tolerance_px) {
  LONGS_EQUAL(count + 1, csv.size());  // the header, then one line a frame
  for (int k = 0; k < count; ++k) {
    double x = 0, y = 0, hw = 0;
    fields(csv[static_cast<std::size_t>(k + 1)], &x, &y, &hw);
    const Eigen::Vector2d truth = offset_of(k);
    CHECK((Eigen::Vector2d(x, y) - truth).norm() <= tolerance_px);
    DOUBLES_EQUAL(kHalfWidth_px, hw, tolerance_px);
  }
}

const std::string kDir = std::string(VF_TEST_TMP_DIR) + "/vftrack_images";

// OpenCV registers its codecs and video backends on first use, for good;
// that happens here, before the tests' leak detection starts.
const bool kOpenCvWarm = [] {
  std::filesystem::create_directories(kDir);
  write_frames(kDir + "/warm_%d.png", 1);
  write_frames(kDir + "/warm.avi", 1);
  return true;
}();
// A line at 30 degrees; the default camera (0.066 mm/px, 640 x 480); the
// printed line 0.54 mm wide.
const std::string kPath = "--path line:0,0,0.020,0.01155";

}  // namespace

TEST_GROUP(VftrackImages) {
  void setup() override {
    std::filesystem::remove_all(kDir);
    std::filesystem::create_directories(kDir);
  }
};

TEST(VftrackImages, testThatWalkingRecordsTheImageCamerasFrames) {
  const Result walk = vftrack("none " + kPath + " --image --walk 0.01 --frames 12 --quiet --record " + kDir +
                              "/f_%03d.png");
  LONGS_EQUAL(0, walk.code);
  const std::vector<std::string> w = lines(walk.out);
  LONGS_EQUAL(13, w.size());  // the header and 12 measurements
  for (int i = 0; i < 12; ++i)
    CHECK_TRUE(std::filesystem::exists(kDir + "/f_" + std::string(i < 10 ? "00" : "0") + std::to_string(i) + ".png"));
  // The mark walks on the path: the image tracker's measurements are near 0 px.
  for (std::size_t i = 1; i < w.size(); ++i) {
    double x = 0, y = 0, hw = 0;
    fields(w[i], &x, &y, &hw);
    CHECK(std::hypot(x, y) < 0.1);
  }
  LONGS_EQUAL(0, vftrack("none " + kPath + " --image --walk 0.01 --frames 5 --quiet --record " + kDir +
                         "/walk.avi > /dev/null").code);
  CHECK(std::filesystem::file_size(kDir + "/walk.avi") > 1000);
}

TEST(VftrackImages, testThatAnImageSequenceIsTrackedAgainstItsTruth) {
  write_frames(kDir + "/s_%02d.png", 10);
  const Result seq = vftrack("none --images " + kDir + "/s_%02d.png --quiet");
  LONGS_EQUAL(0, seq.code);
  check_against_truth(lines(seq.out), 10, 0.1);
}

TEST(VftrackImages, testThatAVideoIsTrackedAgainstItsTruth) {
  write_frames(kDir + "/v.avi", 10);
  const Result seq = vftrack("none --video " + kDir + "/v.avi --quiet");
  LONGS_EQUAL(0, seq.code);
  check_against_truth(lines(seq.out), 10, 0.3);  // Motion-JPEG
}

TEST(VftrackImages, testThatCalibrationFromThePrintedLineGivesTheFootprint) {
  write_frames(kDir + "/c_%02d.png", 6);
  const Result cal = vftrack("none --images " + kDir + "/c_%02d.png --calibrate line:0.54e-3");
  LONGS_EQUAL(0, cal.code);
  double footprint = 0;
  CHECK_EQUAL(1, std::sscanf(cal.out.c_str(), "pixel_footprint_m = %lf", &footprint));
  DOUBLES_EQUAL(0.066e-3, footprint, 0.066e-3 * 0.01);
}

TEST(VftrackImages, testThatImageOptionErrorsExit2) {
  const char* bad[] = {
      "none --path line:0,0,1,0 --image --walk 0.01 --record out.txt",    // not a video or an image pattern
      "none --path line:0,0,1,0 --image --walk 0.01 --record f_%s.png",   // not an integer field
      "none --images x_%03d.png --calibrate circle:1",                     // unknown calibration
      "none --images x_%03d.png --calibrate line:-1",                      // a size out of range
      "none --images x_%03d.png --camera /dev/video0",                     // two sources
      "pty --path line:0,0,1,0 --walk 0.01",                               // --walk plays the controller
      "none --path line:0,0,1,0",                                          // no controller and no walk
      "none --path line:0,0,1,0 --walk 0.01 --record f.avi",               // the model camera draws nothing
      "none --path line:0,0,1,0 --calibrate line:0.001",                   // calibration needs images
      "none --camera /dev/vftrack-no-such-camera",                         // a source that does not open
  };
  for (const char* args : bad) {
    const Result r = vftrack(std::string(args) + " 2>/dev/null");
    if (r.code != 2) std::printf("\nvftrack %s: exit %d\n", args, r.code);
    LONGS_EQUAL(2, r.code);
  }
}
