// vftrack: the tracker stub. It plays the camera and visual tracker of the
// paper (XVision, III-A) for a controller that has none: it reads the
// controller's Telemetry, sees the path the world's camera model would see
// from the reported tool position, and sends TrackerMeasurement frames back
// over the same serial device. Or it replays a recorded measurement log.
//   vftrack /dev/pts/3 --path line:0,0,0.05,0
//   vftrack unix:/tmp/vf.sock --scenario host_sim/scenarios/macro_1mm_s.toml
//   vftrack /dev/ttyACM0 --baud 921600 --replay measurements.csv
// docs/vftrack.md documents the options, the replay CSV and the timing.
#include "option_checks.hpp"
#include "frames.hpp"
#include "input.hpp"
#include "link.hpp"
#include "toml_reader.hpp"
#include "vfsim/world/camera.hpp"
#include "vfsim/world/image_camera.hpp"
#include "vfsim/world/scenario.hpp"

#include <vf/cli_parse.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <memory>
#include <thread>
#include <vector>

#ifdef VFTRACK_IMAGE_IO
#include "vfvision/overlay.hpp"
#else
#include <cerrno>
#include <climits>
#include <cstring>
#include <unistd.h>
#endif

namespace {

using vfsim::world::Vec2d;
using vfsim::world::Vec3d;
namespace proto = vf::protocol;

struct Options {
  std::string device;
  int baud = 115200;
  std::string scenario;
  std::string path;
  std::string replay;
  std::uint64_t seed = 1;
  bool seed_given = false;
  double frame_rate_hz = 0;  // 0: the camera model's (scenario or default)
  double latency_s = -1;     // < 0: the camera model's
  bool no_noise = false;
  long frames = 0;           // stop after this many measurements (0: never)
  int idle_timeout_ms = 0;   // give up when no telemetry comes for this long (0: never)
  double speed = 1.0;        // replay: 1 real time, 0 as fast as the link takes it
  bool quiet = false;
  bool lock_step = false;    // answer every Telemetry with exactly one frame
  bool world_stdin = false;  // lock-step: the camera's time and tool tip come on stdin
  bool image = false;        // camera = "image" whatever the scenario says
  double walk_m_per_s = 0;   // DEVICE none: the mark walks along the path at this speed
  std::string record;        // --record FILE: the image camera's frames with the tracker's overlay
  vftrack::FrameOptions frames_source;  // --video, --images, --camera (docs/vftrack.md, "Images")
};

// --world-stdin (docs/vftrack.md, "Lock-step"): before each Telemetry the
// simulator writes "TICK T_S TIP_X TIP_Y TIP_Z" (vftrack::parse_world_line;
// vfsim writes hex floats, so the doubles arrive exactly). The camera then
// looks at the world's tool tip at the world's time, which the controller's
// Telemetry cannot carry (its position is the sensed one, in float).

// The camera's clock (docs/vftrack.md, "Time"): the Telemetry's time,
// counted from the moment the camera last started. A step back, or a step
// forward over more than kMaxCatchUpFrames frame periods, is a jump of the
// controller's clock (a restart, a bad time stamp): the camera starts again
// there, as one switched on at that moment, with its frames in flight lost.
// So one Telemetry costs at most kMaxCatchUpFrames captures whatever its time.
class CameraClock {
 public:
  static constexpr double kMaxCatchUpFrames = 1000;

  // The camera's time for the controller's t_s; *restart says that the
  // camera must start again first.
  double camera_time(double t_s, double frame_rate_hz, bool* restart) {
    const double step_s = t_s - last_s_;
    *restart = !(step_s >= 0) || step_s * frame_rate_hz > kMaxCatchUpFrames;
    if (*restart) epoch_s_ = t_s;
    jumped_ = *restart && seen_;
    seen_ = true;
    last_s_ = t_s;
    return t_s - epoch_s_;
  }
  // The last restart was a jump (not the first Telemetry's time far from 0).
  bool jumped() const { return jumped_; }
  // The controller's time of the camera's time 0.
  double epoch_s() const { return epoch_s_; }

 private:
  double last_s_ = 0;
  double epoch_s_ = 0;
  bool seen_ = false;
  bool jumped_ = false;
};

// "line:x0,y0,x1,y1" or "sine:amplitude,wavelength,x_start,x_end[,y_offset]", metres.
vfsim::world::PathSpec parse_path_spec(const std::string& spec) {
  const std::size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  std::vector<double> v;
  if (colon != std::string::npos) {
    std::stringstream in(spec.substr(colon + 1));
    std::string item;
    while (std::getline(in, item, ',')) {
      std::size_t used = 0;
      double x = 0;
      try {
        x = std::stod(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != item.size() || item.empty() || !std::isfinite(x))
        throw std::invalid_argument("--path " + spec + ": '" + item + "' is not a number");
      v.push_back(x);
    }
  }
  vfsim::world::PathSpec p;
  if (kind == "line") {
    if (v.size() != 4) throw std::invalid_argument("--path " + spec + ": line needs 4 numbers x0,y0,x1,y1 (m)");
    p.kind = vfsim::world::PathSpec::Kind::Line;
    p.points_m = {Vec3d(v[0], v[1], 0.0), Vec3d(v[2], v[3], 0.0)};
    if ((p.points_m[1] - p.points_m[0]).norm() <= 0)
      throw std::invalid_argument("--path " + spec + ": the line's two points coincide");
  } else if (kind == "sine") {
    if (v.size() != 4 && v.size() != 5)
      throw std::invalid_argument("--path " + spec +
                                  ": sine needs amplitude,wavelength,x_start,x_end[,y_offset] (m)");
    if (v[1] <= 0) throw std::invalid_argument("--path " + spec + ": the wavelength must be > 0");
    if (v[2] == v[3]) throw std::invalid_argument("--path " + spec + ": x_start equals x_end");
    p.kind = vfsim::world::PathSpec::Kind::Sine;
    p.amplitude_m = v[0];
    p.wavelength_m = v[1];
    p.x_start_m = v[2];
    p.x_end_m = v[3];
    p.y_offset_m = v.size() == 5 ? v[4] : 0.0;
  } else {
    throw std::invalid_argument("--path " + spec + ": unknown kind '" + kind + "' (line:... or sine:...)");
  }
  return p;
}

#ifdef VFTRACK_IMAGE_IO
using vfvision::Recorder;
#else
// vftrack without image I/O: OpenCV's videoio and imgcodecs load about 220
// shared libraries at start-up (seconds on a loaded machine), which every
// run of the world's lock-step tracker would pay. A command line that reads
// or writes images is run by vftrack-images (the same program with them),
// next to this executable; so this build never records.
struct Recorder {
  explicit Recorder(const std::string& /*file*/) {}
};

// The options that need image I/O.
bool needs_image_io(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    for (const char* name : {"--record", "--video", "--images", "--camera", "--calibrate", "--line-width-px"}) {
      const std::string n = name;
      if (a == n || a.rfind(n + "=", 0) == 0) return true;
    }
  }
  return false;
}

// Runs vftrack-images from this executable's directory with the same
// arguments; returns only when it cannot.
int run_with_image_io(char** argv) {
  char self[PATH_MAX] = {};
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  std::string dir = n > 0 ? std::string(self, static_cast<std::size_t>(n)) : std::string();
  dir = dir.substr(0, dir.find_last_of('/') + 1);
  const std::string exe = dir + "vftrack-images";
  execv(exe.c_str(), argv);
  std::fprintf(stderr, "vftrack: image sources and --record need %s: %s\n", exe.c_str(), std::strerror(errno));
  return 2;
}
#endif

// One update of the camera model at t_s with the tool tip at `tip` and, for
// the image camera, its rendered frames, tracked, and written to --record
// with the overlay. *arrived: a measurement arrived in *m. False when the
// recording fails (the message is printed).
bool see(vfsim::world::Camera& camera, vfsim::world::ImageCamera* image, Recorder& recorder,
         const Options& o, double t_s, const Vec3d& tip, const vfsim::world::Curve& path, double width_m,
         vfsim::world::ImageMeasurement* m, bool* arrived) {
  const std::uint32_t captured_before = camera.frames_captured();
  *arrived = camera.update(t_s, tip, path, width_m, m);
  if (image == nullptr) return true;
  const std::uint32_t rendered_before = image->frames_rendered();
  image->after_update(camera, captured_before, tip, path, *arrived, m);
#ifdef VFTRACK_IMAGE_IO
  std::string error;
  if (!o.record.empty() && image->frames_rendered() != rendered_before &&
      !recorder.write(vfvision::draw_overlay(image->last_frame(), image->last_estimate(), image->geometry()),
                      camera.params().frame_rate_hz, &error)) {
    std::fprintf(stderr, "vftrack: --record: %s\n", error.c_str());
    return false;
  }
#else
  (void)recorder;
  (void)o;
  (void)rendered_before;
#endif
  return true;
}

struct Model {
  vfsim::world::PathSpec path_spec;
  vfsim::world::Curve path;
  vfsim::world::CameraParams camera;
  vfsim::world::ImageCameraSpec image;  // kind Image: rendered frames and the image tracker
  std::uint64_t seed = 1;
};

// The path and camera, checked before the device is opened.
Model make_model(const Options& o) {
  Model model;
  vfsim::world::PathSpec& path_spec = model.path_spec;
  vfsim::world::CameraParams& cam = model.camera;
  std::uint64_t seed = o.seed;
  if (!o.scenario.empty()) {
    vfsim::world::Scenario s = vfsim::world::load_scenario(o.scenario);
    path_spec = s.path;
    if (o.image) s.image_camera.kind = vfsim::world::CameraKind::Image;
    cam = vfsim::world::camera_model_params(s);
    model.image = s.image_camera;
    if (!o.seed_given) seed = s.seed;
  } else {
    path_spec = parse_path_spec(o.path);
    if (o.image) {
      model.image.kind = vfsim::world::CameraKind::Image;
      cam.point_noise_px = cam.tangent_noise_rad = cam.edge_noise_px = 0;
    }
  }
  if (o.frame_rate_hz > 0) cam.frame_rate_hz = o.frame_rate_hz;
  if (o.latency_s >= 0) cam.latency_s = o.latency_s;
  if (o.no_noise) {
    cam.point_noise_px = 0;
    cam.tangent_noise_rad = 0;
    cam.edge_noise_px = 0;
    cam.dropout_probability = 0;
    model.image.look.noise_sigma = 0;
  }
  model.path = path_spec.build();
  if (model.path.empty()) throw std::invalid_argument("the path has fewer than two points");
  model.seed = seed;
  return model;
}

int track(vflink::Link& link, const Options& o, const Model& model) {
  const vfsim::world::Curve& path = model.path;
  const vfsim::world::PathSpec& path_spec = model.path_spec;
  vfsim::world::Camera camera(model.camera, model.seed);
  auto make_image = [&]() -> std::unique_ptr<vfsim::world::ImageCamera> {
    if (model.image.kind != vfsim::world::CameraKind::Image) return nullptr;
    return std::make_unique<vfsim::world::ImageCamera>(model.image, model.camera, path_spec.width_m, model.seed);
  };
  std::unique_ptr<vfsim::world::ImageCamera> image = make_image();
  Recorder recorder(o.record);
  CameraClock clock;

  // Lock-step (docs/vftrack.md): "nothing this time" is an Ack of the Telemetry.
  auto answer_nothing = [&](const vflink::Frame& f) {
    if (!o.lock_step) return true;
    proto::Ack nothing;
    nothing.acked_id = static_cast<std::uint8_t>(proto::MessageId::Telemetry);
    nothing.acked_sequence = f.sequence;
    if (link.send(nothing)) return true;
    std::fprintf(stderr, "vftrack: cannot write to %s\n", o.device.c_str());
    return false;
  };

  long sent = 0;
  auto last_telemetry = std::chrono::steady_clock::now();
  while (o.frames == 0 || sent < o.frames) {
    const std::vector<vflink::Frame> frames = link.receive(100);
    if (!link.up()) {
      if (!o.quiet) std::fprintf(stderr, "vftrack: the link closed after %ld measurements\n", sent);
      return 0;
    }
    const auto now = std::chrono::steady_clock::now();
    bool any = false;
    for (const vflink::Frame& f : frames) {
      proto::Telemetry t;
      if (!f.as(t)) continue;
      any = true;
      // The camera's clock is the controller's: captures and latency follow
      // the telemetry time stamps, so a run is deterministic for a seed.
      double t_s = static_cast<double>(t.time_us) * 1e-6;
      const Vec3d tool(static_cast<double>(t.x_m[0]), static_cast<double>(t.x_m[1]), static_cast<double>(t.x_m[2]));
      Vec3d seen = tool;
      bool usable = true;
      if (o.world_stdin) {
        std::string line;
        if (!vftrack::read_line(stdin, &line)) {
          if (!o.quiet) std::fprintf(stderr, "vftrack: stdin closed after %ld measurements\n", sent);
          return 0;
        }
        vftrack::WorldLine w;
        const std::string error = vftrack::parse_world_line(line, &w);
        if (!error.empty()) {
          std::fprintf(stderr, "vftrack: --world-stdin line for tick %u: %s; no measurement\n",
                       static_cast<unsigned>(t.tick), error.c_str());
          usable = false;
        } else if (w.tick != t.tick) {
          std::fprintf(stderr, "vftrack: the --world-stdin line is for tick %u, the Telemetry for tick %u\n",
                       static_cast<unsigned>(w.tick), static_cast<unsigned>(t.tick));
          return 1;
        } else {
          t_s = w.t_s;
          seen = Vec3d(w.tip_m[0], w.tip_m[1], w.tip_m[2]);
        }
      }
      if (usable && !tool.allFinite()) {
        std::fprintf(stderr, "vftrack: telemetry tick %u reports a non-finite tool position; no measurement\n",
                     static_cast<unsigned>(t.tick));
        usable = false;
      }
      if (!usable) {
        if (!answer_nothing(f)) return 1;
        continue;
      }
      bool restart = false;
      const double camera_t_s = clock.camera_time(t_s, camera.params().frame_rate_hz, &restart);
      if (restart) {
        camera = vfsim::world::Camera(model.camera, model.seed);
        image = make_image();
        if (!o.quiet)
          std::fprintf(stderr, "vftrack: %s %.6g s at tick %u; the camera starts there\n",
                       clock.jumped() ? "the clock jumped to" : "the first Telemetry is at", t_s,
                       static_cast<unsigned>(t.tick));
      }
      vfsim::world::ImageMeasurement m;
      bool arrived = false;
      if (!see(camera, image.get(), recorder, o, camera_t_s, seen, path, path_spec.width_m, &m, &arrived)) return 1;
      // A dropped frame, or the path out of the image: a real tracker reports nothing.
      if (!arrived || !m.path_visible) {
        if (!answer_nothing(f)) return 1;
        continue;
      }
      if (!link.send(camera.geometry().base_frame_message(m, tool, clock.epoch_s()))) {
        std::fprintf(stderr, "vftrack: cannot write to %s\n", o.device.c_str());
        return 1;
      }
      ++sent;
      if (o.frames != 0 && sent >= o.frames) break;
    }
    if (any) last_telemetry = now;
    if (o.idle_timeout_ms > 0 && now - last_telemetry > std::chrono::milliseconds(o.idle_timeout_ms)) {
      std::fprintf(stderr, "vftrack: no Telemetry from %s for %d ms (is the controller running and sending?)\n",
                   o.device.c_str(), o.idle_timeout_ms);
      return 1;
    }
  }
  if (!o.quiet) std::fprintf(stderr, "vftrack: sent %ld measurements\n", sent);
  return 0;
}

// DEVICE none with --walk: no controller; the tool mark walks along the path
// at a constant speed, 1 ms a step, and every measurement is printed as a
// replay-log line (pixels frame). With --record it writes what the image
// camera saw: a preview of a path, a look and a tracker.
int walk(const Options& o, const Model& model) {
  vfsim::world::Camera camera(model.camera, model.seed);
  std::unique_ptr<vfsim::world::ImageCamera> image;
  if (model.image.kind == vfsim::world::CameraKind::Image)
    image = std::make_unique<vfsim::world::ImageCamera>(model.image, model.camera, model.path_spec.width_m, model.seed);
  Recorder recorder(o.record);
  std::printf("capture_time_s,sequence,frame,point_x,point_y,point_z,tangent_x,tangent_y,tangent_z,half_width\n");
  long sent = 0;
  constexpr double kStep_s = 1e-3;
  for (long k = 0; o.frames == 0 || sent < o.frames; ++k) {
    const double t_s = static_cast<double>(k) * kStep_s;
    const double s_m = o.walk_m_per_s * t_s;
    if (s_m > model.path.length_m()) break;
    const Vec2d on = model.path.point_at(s_m);
    const Vec3d tip(on.x(), on.y(), 0);
    vfsim::world::ImageMeasurement m;
    bool arrived = false;
    if (!see(camera, image.get(), recorder, o, t_s, tip, model.path, model.path_spec.width_m, &m, &arrived)) return 1;
    if (!arrived || !m.path_visible) continue;
    std::printf("%.6f,%u,pixels,%.4f,%.4f,0,%.6f,%.6f,0,%s\n", m.capture_time_s, m.sequence, m.point_px.x(),
                m.point_px.y(), m.tangent.x(), m.tangent.y(),
                m.has_width ? std::to_string(m.half_width_px).c_str() : "");
    ++sent;
  }
  if (!o.quiet) std::fprintf(stderr, "vftrack: walked the path, %ld measurements\n", sent);
  return 0;
}

// The replay log (docs/vftrack.md): this header, then one measurement a line.
constexpr const char* kReplayHeader =
    "capture_time_s,sequence,frame,point_x,point_y,point_z,tangent_x,tangent_y,tangent_z,half_width";

struct ReplayRow {
  double capture_time_s = 0;
  proto::TrackerMeasurement m;
};

std::vector<ReplayRow> read_replay(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot open the replay log");
  std::vector<ReplayRow> rows;
  std::string line;
  int number = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::string where = file + ":" + std::to_string(number);
    if (!header) {
      if (line != kReplayHeader)
        throw std::invalid_argument(where + ": the header must be exactly '" + std::string(kReplayHeader) + "'");
      header = true;
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (cells.size() != 10)
      throw std::invalid_argument(where + ": " + std::to_string(cells.size()) + " columns, the header has 10");
    static const char* names[] = {"capture_time_s", "sequence", "frame", "point_x", "point_y",
                                  "point_z", "tangent_x", "tangent_y", "tangent_z", "half_width"};
    auto number_at = [&](std::size_t i) {
      std::size_t used = 0;
      double x = 0;
      try {
        x = std::stod(cells[i], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != cells[i].size() || cells[i].empty() || !std::isfinite(x))
        throw std::invalid_argument(where + ": " + names[i] + " '" + cells[i] + "' is not a finite number");
      return x;
    };
    ReplayRow r;
    r.capture_time_s = number_at(0);
    if (r.capture_time_s < 0) throw std::invalid_argument(where + ": capture_time_s must be >= 0");
    if (!rows.empty() && r.capture_time_s < rows.back().capture_time_s)
      throw std::invalid_argument(where + ": capture_time_s goes backwards");
    const double seq = number_at(1);
    if (seq < 0 || seq > 4294967295.0 || seq != std::floor(seq))
      throw std::invalid_argument(where + ": sequence must be an integer in [0, 2^32)");
    r.m.sequence = static_cast<std::uint32_t>(seq);
    r.m.capture_time_us = static_cast<std::uint64_t>(std::llround(r.capture_time_s * 1e6));
    if (cells[2] == "base") r.m.frame = static_cast<std::uint8_t>(proto::MeasurementFrame::Base);
    else if (cells[2] == "pixels") r.m.frame = static_cast<std::uint8_t>(proto::MeasurementFrame::Pixels);
    else throw std::invalid_argument(where + ": frame '" + cells[2] + "' must be base or pixels");
    for (std::size_t i = 0; i < 3; ++i) {
      r.m.point[i] = static_cast<float>(number_at(3 + i));
      r.m.tangent[i] = static_cast<float>(number_at(6 + i));
    }
    if (!cells[9].empty()) {
      const double hw = number_at(9);
      if (hw < 0) throw std::invalid_argument(where + ": half_width must be >= 0 (or empty for none)");
      r.m.flags = proto::kHasHalfWidth;
      r.m.half_width = static_cast<float>(hw);
    }
    rows.push_back(r);
  }
  if (!header) throw std::invalid_argument(file + ": empty; the header '" + std::string(kReplayHeader) + "' is missing");
  return rows;
}

int replay(vflink::Link& link, const Options& o, const std::vector<ReplayRow>& rows) {
  const auto t0 = std::chrono::steady_clock::now();
  long sent = 0;
  for (const ReplayRow& r : rows) {
    if (o.frames != 0 && sent >= o.frames) break;
    if (o.speed > 0) {
      // Paced by the log's own capture times (relative to its first row).
      const double due_s = (r.capture_time_s - rows.front().capture_time_s) / o.speed;
      std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(due_s)));
    }
    if (!link.send(r.m)) {
      std::fprintf(stderr, "vftrack: cannot write to %s\n", o.device.c_str());
      return 1;
    }
    ++sent;
    (void)link.receive(0);  // drain the controller's telemetry so its writes never block
  }
  if (!o.quiet) std::fprintf(stderr, "vftrack: replayed %ld measurements from %s\n", sent, o.replay.c_str());
  return 0;
}

}  // namespace

namespace {

int run(int argc, char** argv) {
#ifndef VFTRACK_IMAGE_IO
  if (needs_image_io(argc, argv)) return run_with_image_io(argv);
#endif
  CLI::App app{"vftrack: the tracker stub; sends TrackerMeasurement frames computed from the controller's Telemetry"};
  Options o;
  app.add_option("device", o.device, "/dev/tty..., /dev/pts/N, unix:PATH, unix-listen:PATH, tcp:HOST:PORT, tcp-listen:PORT, pty")
      ->required();
  app.add_option("--baud", o.baud, "baud rate of a tty")->capture_default_str()->check(vflink::integer_in(1, 100000000));
  auto* scenario = app.add_option("--scenario", o.scenario, "a scenario file: its [path] and [camera]")
                       ->check(CLI::ExistingFile);
  auto* path = app.add_option("--path", o.path, "line:x0,y0,x1,y1 or sine:amplitude,wavelength,x_start,x_end[,y_offset] (m)");
  auto* rep = app.add_option("--replay", o.replay, "replay a measurement log (CSV, docs/vftrack.md)")
                  ->check(CLI::ExistingFile);
  scenario->excludes(path)->excludes(rep);
  path->excludes(rep);
  auto* seed = app.add_option("--seed", o.seed, "camera noise seed (default: the scenario's, else 1)")
                   ->check(vflink::unsigned_64());
  app.add_option("--frame-rate-hz", o.frame_rate_hz, "override the camera's frame rate")
      ->check(vflink::number_in(1e-3, 1e4));
  app.add_option("--latency-s", o.latency_s, "override the camera's latency")->check(vflink::number_in(0, 10));
  app.add_flag("--no-noise", o.no_noise, "no sub-pixel, tangent or edge noise and no dropouts");
  app.add_option("--frames", o.frames, "stop after this many measurements (0: never)")
      ->check(vflink::integer_in(0, 1000000000000LL));
  app.add_option("--idle-timeout-ms", o.idle_timeout_ms, "fail when no Telemetry arrives for this long (0: wait forever)")
      ->check(vflink::integer_in(0, 86400000));
  app.add_option("--speed", o.speed, "replay pace: 1 real time, 2 twice as fast, 0 as fast as possible")
      ->check(vflink::number_in(0, 1e6))
      ->capture_default_str();
  app.add_flag("--quiet", o.quiet, "no summary on stderr");
  app.add_flag("--lock-step", o.lock_step,
               "answer every Telemetry with exactly one frame: the measurement, or an Ack of the Telemetry when none arrived")
      ->excludes(rep);
  app.add_flag("--world-stdin", o.world_stdin,
               "lock-step: before each Telemetry read 'TICK T_S X Y Z' on stdin, the camera's time and the true tool tip")
      ->needs("--lock-step");
  // Images (docs/vftrack.md): a camera, a video or an image sequence instead of the world.
  vftrack::FrameOptions& fo = o.frames_source;
  auto* video = app.add_option("--video", fo.video, "track the frames of a video file")->check(CLI::ExistingFile);
  auto* images = app.add_option("--images", fo.images, "track an image sequence, a printf pattern (frame_%04d.png)");
  auto* v4l2 = app.add_option("--camera", fo.camera, "track a V4L2 camera (/dev/video0)");
  for (auto* source : {video, images, v4l2}) source->excludes(scenario)->excludes(path)->excludes(rep);
  video->excludes(images)->excludes(v4l2);
  images->excludes(v4l2);
  app.add_option("--calibrate", fo.calibrate,
                 "with an image source: print the pixel footprint from line:WIDTH_M or checkerboard:SQUARE_M");
  app.add_option("--line-width-px", fo.line_width_px, "with an image source: the line's width in px (0: learn it)")
      ->check(vflink::number_in(0, 1000));
  app.add_option("--record", o.record, "write the frames with the tracked curve drawn over them (FILE.avi or frame_%04d.png)");
  app.add_option("--walk", o.walk_m_per_s,
                 "DEVICE none: walk the tool mark along the path at this speed (m/s), print the measurements")
      ->check(vflink::number_in(1e-9, 10));
  app.add_flag("--image", o.image, "camera = image: render the frames and track them (default: the scenario's camera)")
      ->excludes(rep);
  VF_CLI_PARSE(app, argc, argv)
  o.seed_given = seed->count() > 0;
  const bool image_source = !fo.video.empty() || !fo.images.empty() || !fo.camera.empty();
  if (o.scenario.empty() && o.path.empty() && o.replay.empty() && !image_source) {
    std::fprintf(stderr, "vftrack: give one of --scenario FILE, --path SPEC, --replay FILE.csv, --video FILE, "
                         "--images PATTERN or --camera DEVICE\n");
    return 2;
  }
#ifdef VFTRACK_IMAGE_IO
  if (!o.record.empty()) {
    const std::string problem = vfvision::Recorder::check_name(o.record);
    if (!problem.empty()) {
      std::fprintf(stderr, "vftrack: %s\n", problem.c_str());
      return 2;
    }
  }
  if (image_source) {
    fo.record = o.record;
    fo.frames = o.frames;
    fo.quiet = o.quiet;
    const std::string problem = vftrack::check_frame_options(fo);
    if (!problem.empty()) {
      std::fprintf(stderr, "vftrack: %s\n", problem.c_str());
      return 2;
    }
    if (o.lock_step) {
      std::fprintf(stderr, "vftrack: --lock-step needs the world (--scenario or --path), not an image source\n");
      return 2;
    }
  } else if (!fo.calibrate.empty() || fo.line_width_px > 0) {
    std::fprintf(stderr, "vftrack: --calibrate and --line-width-px need an image source (--video, --images, --camera)\n");
    return 2;
  }
#endif
  if (o.device == "none" && !image_source && (o.walk_m_per_s <= 0 || !o.replay.empty())) {
    std::fprintf(stderr, "vftrack: DEVICE none (no controller) needs an image source, or --walk with --scenario or --path\n");
    return 2;
  }
  if (o.walk_m_per_s > 0 && o.device != "none") {
    std::fprintf(stderr, "vftrack: --walk needs DEVICE none (it plays the controller itself)\n");
    return 2;
  }

  try {
#ifdef VFTRACK_IMAGE_IO
    if (image_source && (o.device == "none" || !fo.calibrate.empty()))
      return vftrack::track_frames(nullptr, fo);
#endif
    Model model;
    std::vector<ReplayRow> rows;
    if (!image_source && o.replay.empty()) model = make_model(o);
    else if (!image_source) rows = read_replay(o.replay);
    if (!image_source && !o.record.empty() && model.image.kind != vfsim::world::CameraKind::Image)
      throw std::invalid_argument("--record needs the image camera (--image, or a scenario with camera = \"image\")");
    if (o.walk_m_per_s > 0) return walk(o, model);
    vflink::Link link;
    if (!link.open(o.device, o.baud)) {
      std::fprintf(stderr, "vftrack: %s\n", link.error().c_str());
      return 2;
    }
    if (!link.peer().empty()) std::printf("link: %s\n", link.peer().c_str());
    std::fflush(stdout);
#ifdef VFTRACK_IMAGE_IO
    if (image_source) return vftrack::track_frames(&link, fo);
#endif
    return o.replay.empty() ? track(link, o, model) : replay(link, o, rows);
  } catch (const vfsim::ConfigError& e) {
    std::fprintf(stderr, "vftrack: %s\n", e.what());
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "vftrack: %s\n", e.what());
  }
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  return vf::cli::run_reporting_errors("vftrack", [&] { return run(argc, argv); });
}
