#pragma once
// What the rendered camera frames look like and how the line tracker
// searches them (docs/vftrack.md, "The image tracker"). Plain data, no
// OpenCV: the world's scenario carries these.
#include <Eigen/Core>

#include <array>

namespace vfvision {

using Vec2 = Eigen::Vector2d;

// The image plane: pixel (col, row) of a width x height frame, and the
// tracker's coordinates, relative to the tool mark, x right and y up, px.
// The mark sits at the image centre plus `mark_offset_px` (the world's
// CameraParams convention, camera.hpp).
struct ImageGeometry {
  int width_px = 640;
  int height_px = 480;
  Vec2 mark_offset_px = Vec2::Zero();

  // The image-plane point (relative to the mark) of a pixel position
  // (col, row); pixel centres are at whole numbers.
  Vec2 to_plane(double col, double row) const {
    return Vec2(col + 0.5 - 0.5 * width_px - mark_offset_px.x(), 0.5 * height_px - 0.5 - row - mark_offset_px.y());
  }
  // The inverse: (col, row) of an image-plane point.
  Vec2 to_pixel(const Vec2& plane) const {
    return Vec2(plane.x() + mark_offset_px.x() + 0.5 * width_px - 0.5,
                0.5 * height_px - 0.5 - (plane.y() + mark_offset_px.y()));
  }
};

// The printed path's look: "print" is a black line on white paper, "hair"
// a dark hair on yellow (III-A, III-B). Colours are BGR, 0..255.
struct RenderParams {
  std::array<double, 3> ink_bgr{{25, 25, 25}};
  std::array<double, 3> paper_bgr{{235, 235, 235}};
  double blur_sigma_px = 1.0;        // optics: a Gaussian point spread, 1 sigma
  double noise_sigma = 2.0;          // sensor: white Gaussian noise per channel, grey levels
  double lighting_gradient = 0.15;   // illumination falls by this fraction across the image diagonal
  bool tool_shadow = true;           // the tool's soft shadow on the task plane
  Vec2 shadow_offset_px = Vec2(-150, -110);  // its centre, image plane, relative to the mark
  double shadow_radius_px = 70;
  double shadow_depth = 0.35;        // the fraction of light it takes away at its centre
};

// The local search (docs/vftrack.md): profiles along normals to the
// predicted curve, both edges of the dark line located to sub-pixel
// precision, a local quadratic fitted through the centres.
struct TrackerParams {
  int profiles = 9;                  // profiles along the predicted curve (odd)
  double profile_spacing_px = 4.0;   // between profiles, along the curve
  double search_px = 12.0;           // how far beyond the expected edges a profile looks
  // The line's half-width when known (the printed width over the pixel
  // footprint), 0 when not: then the first track's width is kept. A new
  // track must match it within 40 %, so a blob or a shadow is not taken
  // for the line.
  double expected_half_width_px = 0;
  double min_half_width_px = 0.8;    // the narrowest line it accepts
  double max_half_width_px = 60.0;   // the widest
  double min_edge_gradient = 10.0;   // grey levels per px at an edge
  double min_confidence = 0.5;       // below this the frame gives no measurement
  double max_fit_rms_px = 0.8;       // a fit worse than this is not the line
  double acquire_step_px = 12.0;     // rows and columns scanned to (re)acquire
};

}  // namespace vfvision
