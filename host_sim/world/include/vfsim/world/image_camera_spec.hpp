#pragma once
// Which camera a scenario uses (docs/scenario-format.md, [scenario] camera):
// "model", the geometric camera model of camera.hpp, or "image", frames
// rendered from the same camera pose and searched by the image tracker
// (host_sim/vision, docs/vftrack.md). Plain data, no OpenCV.
#include "vfvision/params.hpp"

#include <cstdint>

namespace vfsim {
class TomlReader;
}

namespace vfsim::world {

struct Scenario;

enum class CameraKind : std::uint8_t { Model, Image };

struct ImageCameraSpec {
  CameraKind kind = CameraKind::Model;
  double line_width_m = 0.54e-3;  // the printed line when [path] has no width_m (III-B: 0.54 mm)
  vfvision::RenderParams look;
  vfvision::TrackerParams tracker;
};

// Reads [scenario] camera and the optional [camera.image] table (keys in
// docs/scenario-format.md); throws ConfigError naming the key.
void read_image_camera(const TomlReader& r, Scenario& s);

}  // namespace vfsim::world
