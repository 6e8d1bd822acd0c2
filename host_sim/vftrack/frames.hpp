#pragma once
// vftrack's image sources (docs/vftrack.md, "Images"): a video file, an
// image sequence or a V4L2 camera, searched frame by frame by the image
// tracker (host_sim/vision); the measurements go to the controller in the
// pixels frame, or as replay-log lines on stdout without a link. And the
// calibration step: the pixel footprint from a printed line of known width
// or a checkerboard of known square size.
#include "link.hpp"

#include <string>

namespace vftrack {

struct FrameOptions {
  std::string video;        // --video FILE
  std::string images;       // --images PATTERN (frame_%04d.png)
  std::string camera;       // --camera /dev/videoN
  std::string record;       // --record FILE
  std::string calibrate;    // --calibrate line:WIDTH_M | checkerboard:SQUARE_M
  double line_width_px = 0; // the line's width when known (0: the first track's)
  long frames = 0;          // stop after this many frames (0: the source's end)
  bool quiet = false;
};

// "" when the options make sense, else what is wrong (checked before any
// source or device is opened).
std::string check_frame_options(const FrameOptions& o);

// Tracks the source's frames; sends each confident measurement over `link`
// (null: prints replay-log lines on stdout). Exit code: 0 done, 1 a source
// or link failure, 2 a source that cannot be opened.
int track_frames(vflink::Link* link, const FrameOptions& o);

}  // namespace vftrack
