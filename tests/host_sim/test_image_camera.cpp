// The image camera in the world (camera = "image"): the scenario keys, and
// that delivered measurements carry what the image tracker found in the
// rendered frames, at the model camera's times.
#include "vfsim/world/image_camera.hpp"
#include "vfsim/world/scenario.hpp"
#include "toml_reader.hpp"

#include <CppUTest/TestHarness.h>

#include <fstream>
#include <string>

using namespace vfsim::world;

namespace {

const char* kScenario = R"([scenario]
name = "t"
camera = "image"
[path]
kind = "line"
start_m = [-0.02, 0.0]
end_m = [0.02, 0.0]
[task]
kind = "follow"
start_m = [0.0, 0.0]
[controller]
fixture = "curve"
[operator]
kind = "autonomous"
)";

std::string load_error(const std::string& text, Scenario* out = nullptr) {
  const std::string path = std::string(VF_TEST_TMP_DIR) + "/image_camera_test.toml";
  std::ofstream(path) << text;
  try {
    const Scenario s = load_scenario(path);
    if (out != nullptr) *out = s;
  } catch (const vfsim::ConfigError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Runs the model camera and the image camera for `duration_s` at 1 kHz with
// the tip `across_m` to the left of the line; counts the delivered frames
// and the visible ones, and the largest error of a visible point against
// the truth (0, across) px.
struct Seen {
  int delivered = 0, visible = 0;
  double worst_px = 0;
};
Seen watch(const Scenario& s, double across_m, double duration_s) {
  const Curve path = s.path.build();
  Camera camera(camera_model_params(s), 7);
  const std::unique_ptr<ImageCamera> image = make_image_camera(s, 7);
  Seen seen;
  for (int k = 0; k < static_cast<int>(duration_s * 1000); ++k) {
    const double t = k * 1e-3;
    const Vec3d tip(-0.01 + 0.01 * t, -across_m, 0);
    ImageMeasurement m;
    const std::uint32_t before = camera.frames_captured();
    const bool delivered = camera.update(t, tip, path, s.path.width_m, &m);
    image->after_update(camera, before, tip, path, delivered, &m);
    if (!delivered) continue;
    ++seen.delivered;
    if (!m.path_visible) continue;
    ++seen.visible;
    const Vec2d truth(0, across_m / s.camera.pixel_footprint_m);
    seen.worst_px = std::max(seen.worst_px, (m.point_px - truth).norm());
  }
  return seen;
}

const bool kOpenCvWarm = [] {
  Scenario s;
  (void)load_error(kScenario, &s);
  (void)watch(s, 0, 0.05);
  return true;
}();

}  // namespace

TEST_GROUP(ImageCamera){};

TEST(ImageCamera, testThatTheScenarioKeysAreReadAndCheckedByName) {
  Scenario s;
  STRCMP_EQUAL("", load_error(kScenario, &s).c_str());
  CHECK(s.image_camera.kind == CameraKind::Image);
  std::string model = kScenario;
  model.replace(model.find("camera = \"image\""), 16, "camera = \"model\"");
  STRCMP_EQUAL("", load_error(model, &s).c_str());
  CHECK(s.image_camera.kind == CameraKind::Model);
  std::string bad = kScenario;
  bad.replace(bad.find("camera = \"image\""), 16, "camera = \"photo\"");
  const std::string e1 = load_error(bad);
  CHECK(contains(e1, "[scenario]") && contains(e1, "camera") && contains(e1, "\"model\" or \"image\""));
  const std::string e2 = load_error(std::string(kScenario) + "[camera.image]\nglow = 1\n");
  CHECK(contains(e2, "[camera.image]") && contains(e2, "glow"));
  const std::string e3 = load_error(std::string(kScenario) + "[camera.image]\nstyle = \"neon\"\n");
  CHECK(contains(e3, "style") && contains(e3, "hair"));
  const std::string e4 = load_error(std::string(kScenario) + "[camera.image]\nnoise_sigma = -1\n");
  CHECK(contains(e4, "noise_sigma"));
  const std::string e5 = load_error(std::string(kScenario) + "[camera.image]\nprofiles = 8\n");
  CHECK(contains(e5, "profiles") && contains(e5, "odd"));
  STRCMP_EQUAL("", load_error(std::string(kScenario) + "[camera.image]\nstyle = \"hair\"\nline_width_m = 80e-6\n"
                              "tool_shadow = false\nshadow_offset_px = [10, 20]\n", &s).c_str());
  DOUBLES_EQUAL(80e-6, s.image_camera.line_width_m, 1e-12);
  CHECK_FALSE(s.image_camera.look.tool_shadow);
  DOUBLES_EQUAL(20, s.image_camera.look.shadow_offset_px.y(), 1e-12);
}

TEST(ImageCamera, testThatDeliveredMeasurementsAreTheImageTrackers) {
  Scenario s;
  STRCMP_EQUAL("", load_error(kScenario, &s).c_str());
  // The tip 0.2 mm (3 px) to the right of the line: the tracker finds it 3 px
  // to the left, every frame, at the model's rate (30 Hz over 0.5 s).
  const Seen seen = watch(s, 0.2e-3, 0.5);
  CHECK(seen.delivered >= 13 && seen.delivered <= 15);
  LONGS_EQUAL(seen.delivered, seen.visible);
  CHECK(seen.worst_px <= 0.1);
  // Ink the colour of the paper: the model camera would see the path, the
  // image camera sees nothing, and no measurement is visible.
  s.image_camera.look.ink_bgr = s.image_camera.look.paper_bgr;
  const Seen blind = watch(s, 0.2e-3, 0.5);
  LONGS_EQUAL(seen.delivered, blind.delivered);
  LONGS_EQUAL(0, blind.visible);
}

TEST(ImageCamera, testThatTheModelCameraHasNoNoiseOfItsOwnWithImages) {
  Scenario s;
  STRCMP_EQUAL("", load_error(kScenario, &s).c_str());
  const CameraParams c = camera_model_params(s);
  DOUBLES_EQUAL(0, c.point_noise_px, 0);
  DOUBLES_EQUAL(0, c.tangent_noise_rad, 0);
  DOUBLES_EQUAL(0, c.edge_noise_px, 0);
  s.image_camera.kind = CameraKind::Model;
  CHECK(camera_model_params(s).point_noise_px > 0);
  CHECK(make_image_camera(s, 1) == nullptr);
}
