#pragma once
// SCENARIO.toml: one experiment of the paper (or your own), in SI units.
// docs/scenario-format.md documents every table and key. Loading is strict:
// unknown keys, wrong types and out-of-range values are errors that name the
// file, the line, the key and what is wrong (vfsim::ConfigError).
#include "vfsim/world/camera.hpp"
#include "vfsim/world/controller.hpp"
#include "vfsim/world/curve.hpp"
#include "vfsim/world/force_sensor.hpp"
#include "vfsim/world/human_operator.hpp"
#include "vfsim/world/image_camera_spec.hpp"
#include "vfsim/world/robot.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace vfsim::world {

struct PathSpec {
  enum class Kind : std::uint8_t { Sine, Line, Polyline, Helix } kind = Kind::Sine;
  double amplitude_m = 0.035;
  double wavelength_m = 0.070;
  double x_start_m = 0.035;
  double x_end_m = -0.035;
  double y_offset_m = 0;
  double phase_x_m = 0;
  double step_m = 1e-4;
  std::vector<Vec3d> points_m;  // line: 2 points; polyline: >= 2 (z = 0 in the task plane)
  // Helix (Curve::helix): about the axis through helix_center_m along z.
  double radius_m = 0;
  double pitch_m = 0;           // rise per turn
  double turns = 0;             // negative: clockwise seen from +z
  Vec2d helix_center_m = Vec2d::Zero();
  double z_start_m = 0;
  double phase_deg = 0;         // the start's angle about the axis, from +x
  double width_m = 0;           // printed line width; > 0 makes the tracker follow both edges
  // The radius of the C1 arcs that replace corners (vertices turning by more
  // than 10 degrees) in what is tracked and followed (guided_path.hpp); 0: none.
  double corner_radius_m = 1e-3;
  Curve build() const;
};

struct TaskSpec {
  enum class Kind : std::uint8_t { Follow, Avoid, Position } kind = Kind::Follow;
  Vec3d start_m = Vec3d::Zero();   // z = 0 unless [robot] planar = false
  Vec3d target_m = Vec3d::Zero();
  bool along_path = false;            // position task: reach the target by following the path to it
  Circle obstacle;
  double obstacle_clearance_m = 1.0e-3;
  double leave_threshold_m = 0.5e-3;  // off the path by more than this = avoiding
  double finish_tolerance_m = 0.5e-3;
};

struct OperatorSpec {
  enum class Kind : std::uint8_t { Human, Autonomous } kind = Kind::Human;
  OperatorParams human;
  double autonomous_force_N = 10.0;
};

struct StudySpec {
  int subjects = 1;
  int trials = 1;
  std::string sweep_key;             // e.g. "controller.c_tau"; empty: no sweep
  std::vector<double> sweep_values;
  bool active() const { return subjects > 1 || trials > 1 || !sweep_key.empty(); }
};

// The paper's reported numbers for one condition (Tables I-VI, III-B).
struct PaperRow {
  std::string condition;             // the sweep value as written, or "" for a single run
  std::map<std::string, double> metrics;
  std::map<std::string, double> upper_bounds;  // "< 0.4": the paper gives a bound, not a value
};

// An ordering the paper's text draws, lowest first ([[paper.ordering]]): the
// conditions of `order` in that order, or `lowest` below every other
// condition with a paper row, or (a single run) this scenario's value below
// scenario `below`'s.
struct PaperOrdering {
  std::string metric;
  std::vector<std::string> order;
  std::string lowest;
  std::string below;
};

struct OutputSpec {
  enum class Trace : std::uint8_t { All, First, None } trace = Trace::First;
  bool plots = true;
};

// [scenario] limits (docs/scenario-format.md): one run is at most an hour of
// task after at most a minute of tare; the name is one path component.
constexpr double kMaxDuration_s = 3600;
constexpr double kMaxTare_s = 60;
constexpr std::size_t kMaxScenarioNameLength = 100;

struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  std::string paper_section;
  std::uint64_t seed = 1;
  double tick_hz = 1000;
  double duration_s = 120;   // time limit of one run, (0, kMaxDuration_s]
  double tare_s = 0.1;       // hands off, force sensor tare, before the task starts; [0, kMaxTare_s]
  PathSpec path;
  TaskSpec task;
  RobotParams robot;
  ForceSensorParams force_sensor;
  CameraParams camera;
  ImageCameraSpec image_camera;  // [scenario] camera and [camera.image]
  ControllerSpec controller;
  OperatorSpec op;
  StudySpec study;
  std::vector<PaperRow> paper;
  std::vector<PaperOrdering> paper_orderings;
  OutputSpec output;
  double fine_scheme_index = 1;  // the sweepable form of controller.positioning.scheme
};

// Reads and validates a scenario file. Throws vfsim::ConfigError.
Scenario load_scenario(const std::string& path);

// The keys a [study] may sweep, and setting one on a scenario. Throws
// ConfigError naming `where` for an unknown key.
std::vector<std::string> sweepable_keys();
void apply_sweep(Scenario& s, const std::string& key, double value, const std::string& where);

// Metric names a [[paper.row]] may give.
std::vector<std::string> known_metrics();

}  // namespace vfsim::world
