#pragma once
// The camera's frame of the task plane: the printed path (or hair) drawn
// with exact per-pixel coverage, then lighting, the tool's shadow, optics
// blur and sensor noise (docs/vftrack.md, "Rendered frames"). The caller
// projects the path into the image plane with its camera model; the
// renderer knows pixels only.
#include "vfvision/params.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace vfvision {

// A renderer for one camera and look: the illumination (lighting gradient
// and the tool's shadow) is computed once, since it does not depend on the
// path.
class Renderer {
 public:
  Renderer(const RenderParams& look, const ImageGeometry& geometry);
  // See render_frame.
  void render(const std::vector<Vec2>& path_plane_px, double half_width_px, std::uint64_t seed, cv::Mat* frame);
  const ImageGeometry& geometry() const { return g_; }

 private:
  RenderParams look_;
  ImageGeometry g_;
  cv::Mat gain_;  // CV_32F, the illumination of each pixel, 1 = full
  // Scratch images kept from frame to frame (no allocation per frame).
  cv::Mat cover_, noise_;
};

// Renders the polyline `path_plane_px` (image-plane points relative to the
// mark, in order) as a line of half-width `half_width_px` into a BGR frame
// (CV_8UC3) of `geometry`'s size. The noise comes from `seed`: the same seed
// and path give the same frame.
void render_frame(const std::vector<Vec2>& path_plane_px, double half_width_px, const RenderParams& look,
                  const ImageGeometry& geometry, std::uint64_t seed, cv::Mat* frame);

// An occluder for tests and demonstrations: a filled disc of `bgr` at an
// image-plane centre (relative to the mark), drawn over a frame.
void draw_occluder(cv::Mat* frame, const ImageGeometry& geometry, const Vec2& centre_plane_px, double radius_px,
                   const std::array<double, 3>& bgr);

// The distance from an image-plane point to a polyline, px (the renderer's
// ground truth for the tracker's point).
double distance_to_polyline(const std::vector<Vec2>& polyline, const Vec2& p);

}  // namespace vfvision
