// vfvision_bench: the image tracker's time per frame, on one core, at the
// paper's two camera formats (docs/benchmarks.md): 640 x 480 of the printed
// sine (0.54 mm line at 0.066 mm/px) and 320 x 240 of an 80 um hair at
// 1 um/px. The frames are rendered first (that time is reported apart); the
// tracker is timed alone, frame by frame, as the mark walks along the path.
#include "vfvision/line_tracker.hpp"
#include "vfvision/render.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>
#include <vf/cli_parse.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

namespace {

using vfvision::Vec2;
using Clock = std::chrono::steady_clock;

struct Format {
  const char* name;
  int width, height;
  double footprint_m, line_width_m, amplitude_m, wavelength_m, step_m;
  bool hair;
};

double us(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

int bench(const Format& f, int frames) {
  vfvision::ImageGeometry g;
  g.width_px = f.width;
  g.height_px = f.height;
  vfvision::RenderParams look;
  look.noise_sigma = 3;
  if (f.hair) {
    look.ink_bgr = {{40, 50, 60}};
    look.paper_bgr = {{60, 210, 230}};
    look.shadow_radius_px = 40;
    look.shadow_offset_px = Vec2(-75, -55);
  }
  vfvision::Renderer renderer(look, g);
  vfvision::TrackerParams tp;
  tp.expected_half_width_px = 0.5 * f.line_width_m / f.footprint_m;
  vfvision::LineTracker tracker(tp);
  const double kPi = 3.14159265358979323846;
  const double a = f.amplitude_m / f.footprint_m, lambda = f.wavelength_m / f.footprint_m;
  auto y = [&](double x) { return a * std::sin(2 * kPi * x / lambda); };
  std::vector<double> track_us, render_us;
  double worst_error = 0, sum_error = 0;
  int found = 0;
  cv::Mat frame;
  for (int k = 0; k < frames; ++k) {
    const double x0 = f.step_m / f.footprint_m * k;
    std::vector<Vec2> path;
    for (double x = x0 - f.width; x <= x0 + f.width; x += 1.0) path.emplace_back(x - x0, y(x) - y(x0) + 0.5);
    const auto r0 = Clock::now();
    renderer.render(path, tp.expected_half_width_px, static_cast<std::uint64_t>(k + 1), &frame);
    const auto t0 = Clock::now();
    const vfvision::LineEstimate e = tracker.track(frame, g);
    const auto t1 = Clock::now();
    render_us.push_back(us(t0 - r0));
    track_us.push_back(us(t1 - t0));
    if (e.found) {
      ++found;
      const double err = vfvision::distance_to_polyline(path, e.point_px);
      worst_error = std::max(worst_error, err);
      sum_error += err;
    }
  }
  auto stats = [](std::vector<double> v, double* median, double* p99, double* mean) {
    std::sort(v.begin(), v.end());
    *median = v[v.size() / 2];
    *p99 = v[std::min(v.size() - 1, v.size() * 99 / 100)];
    double s = 0;
    for (double x : v) s += x;
    *mean = s / static_cast<double>(v.size());
  };
  double tm = 0, t99 = 0, tmean = 0, rm = 0, r99 = 0, rmean = 0;
  stats(track_us, &tm, &t99, &tmean);
  stats(render_us, &rm, &r99, &rmean);
  std::printf("%-9s %dx%d  %d frames, %d found, point error mean %.3f px, max %.3f px\n", f.name, f.width, f.height,
              frames, found, found ? sum_error / found : 0.0, worst_error);
  std::printf("          tracker: median %.1f us, mean %.1f us, p99 %.1f us per frame\n", tm, tmean, t99);
  std::printf("          renderer: median %.0f us, mean %.0f us per frame\n", rm, rmean);
  return found == frames ? 0 : 1;
}

int run(int argc, char** argv) {
  CLI::App app{"vfvision_bench: the image tracker's time per frame at 640x480 and 320x240"};
  int frames = 300;
  app.add_option("--frames", frames, "frames per format")->check(CLI::Range(1, 100000))->capture_default_str();
  VF_CLI_PARSE(app, argc, argv)
  cv::setNumThreads(1);  // one core
  // Macro: the mark moves 10 mm/s at 30 Hz; micro: 0.1 mm/s at 60 Hz.
  const Format macro{"macro", 640, 480, 0.066e-3, 0.54e-3, 0.035, 0.070, 0.010 / 30, false};
  const Format micro{"micro", 320, 240, 1e-6, 80e-6, 20e-6, 400e-6, 0.1e-3 / 60, true};
  const int a = bench(macro, frames);
  const int b = bench(micro, frames);
  return a | b;
}

}  // namespace

int main(int argc, char** argv) {
  return vf::cli::run_reporting_errors("vfvision_bench", [&] { return run(argc, argv); });
}
