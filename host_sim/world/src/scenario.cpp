#include "vfsim/world/scenario.hpp"

#include "toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace vfsim::world {

namespace {

constexpr double kInf = 1e300;

// Reads an optional number into `field`, checking its range.
void opt(const TomlReader& r, const toml::table& t, std::string_view where, std::string_view key,
         double& field, double lo = -kInf, double hi = kInf, bool lo_open = false) {
  if (r.has(t, key)) field = r.number_in(t, where, key, lo, hi, lo_open, false);
}

// Reads an optional parameter of the core into `field`, checking it against
// its row of the parameter table (vf/parameters.hpp).
void opt_param(const TomlReader& r, const toml::table& t, std::string_view where, std::string_view key,
               vf::ParamKey row, double& field) {
  if (r.has(t, key)) field = r.param(t, where, key, row);
}

void opt_param(const TomlReader& r, const toml::table& t, std::string_view where, std::string_view key,
               vf::ParamKey row, int& field) {
  if (r.has(t, key)) field = static_cast<int>(r.integer_param(t, where, key, row));
}

// A point given as [x, y] (z = 0) or [x, y, z]. Off the task plane z = 0
// it is an error unless [robot] planar = false.
void check_in_plane(const TomlReader& r, const Scenario& s, const toml::node* at, std::string_view where,
                    std::string_view key, const Vec3d& p) {
  if (!s.robot.planar || p.z() == 0) return;
  std::ostringstream msg;
  msg << "z = " << p.z() << " is off the task plane z = 0 ([robot] planar = true); a 3-D point needs [robot] planar = false";
  r.fail(at, where, key, msg.str());
}

Vec3d point3(const TomlReader& r, const Scenario& s, const toml::table& t, std::string_view where,
             std::string_view key) {
  const Vec3d p = r.vec3(t, where, key).cast<double>();
  check_in_plane(r, s, t.get(key), where, key, p);
  return p;
}

// A position of the world, each coordinate in its row's range.
Vec3d position(const TomlReader& r, const Scenario& s, const toml::table& t, std::string_view where,
               std::string_view key, vf::ParamKey row) {
  const Vec3d p = r.vec3_param(t, where, key, row).cast<double>();
  check_in_plane(r, s, t.get(key), where, key, p);
  return p;
}

void opt_positive(const TomlReader& r, const toml::table& t, std::string_view where,
                  std::string_view key, double& field) {
  opt(r, t, where, key, field, 0.0, kInf, true);
}

void opt_nonnegative(const TomlReader& r, const toml::table& t, std::string_view where,
                     std::string_view key, double& field) {
  opt(r, t, where, key, field, 0.0, kInf, false);
}

Vec2d vec2(const TomlReader& r, const toml::table& t, std::string_view where, std::string_view key) {
  const vf::Vec3 v = r.vec3(t, where, key);
  return {static_cast<double>(v.x()), static_cast<double>(v.y())};
}

std::string choice(const TomlReader& r, const toml::table& t, std::string_view where,
                   std::string_view key, std::initializer_list<std::string_view> allowed,
                   std::string fallback) {
  if (!r.has(t, key)) return fallback;
  const std::string v = r.string(t, where, key);
  for (std::string_view a : allowed)
    if (a == v) return v;
  std::string list;
  for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  r.fail(t.get(key), where, key, "unknown value \"" + v + "\" (expected one of: " + list + ")");
}

// The name is the run's directory under --out and its key in results.json:
// one path component, made of letters, digits, '_', '-' and '.', not
// starting with '.' (so never "", ".", ".." or a hidden file).
std::string name_problem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.size() > kMaxScenarioNameLength)
    return "is " + std::to_string(name.size()) + " characters long (at most " +
           std::to_string(kMaxScenarioNameLength) + ")";
  if (name.front() == '.') return "must not start with '.' (it names a directory)";
  for (const char ch : name) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' ||
                    ch == '-' || ch == '.';
    if (!ok) return "may hold only letters, digits, '_', '-' and '.' (it names a directory), not '" + std::string(1, ch) + "'";
  }
  return "";
}

void read_scenario_table(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "scenario", "[scenario]", true);
  const char* w = "[scenario]";
  r.check_keys(*t, w, {"name", "description", "paper_section", "seed", "tick_hz", "duration_s", "tare_s",
                       "camera"});
  s.name = r.string(*t, w, "name");
  if (const std::string problem = name_problem(s.name); !problem.empty()) r.fail(t->get("name"), w, "name", problem);
  if (r.has(*t, "description")) s.description = r.string(*t, w, "description");
  if (r.has(*t, "paper_section")) s.paper_section = r.string(*t, w, "paper_section");
  if (r.has(*t, "seed")) {
    const std::int64_t seed = r.integer(*t, w, "seed");
    if (seed < 0) r.fail(t->get("seed"), w, "seed", "must be >= 0");
    s.seed = static_cast<std::uint64_t>(seed);
  }
  opt(r, *t, w, "tick_hz", s.tick_hz, 100.0, 10000.0);
  opt(r, *t, w, "duration_s", s.duration_s, 0.0, kMaxDuration_s, true);
  opt(r, *t, w, "tare_s", s.tare_s, 0.0, kMaxTare_s);
}

void read_path(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "path", "[path]", true);
  const char* w = "[path]";
  PathSpec& p = s.path;
  const std::string kind = choice(r, *t, w, "kind", {"sine", "line", "polyline", "helix"}, "sine");
  if (kind == "sine") {
    r.check_keys(*t, w, {"kind", "amplitude_m", "wavelength_m", "x_start_m", "x_end_m", "y_offset_m",
                         "phase_x_m", "step_m", "width_m", "corner_radius_m"});
    p.kind = PathSpec::Kind::Sine;
    p.amplitude_m = r.number(*t, w, "amplitude_m");
    p.wavelength_m = r.number_in(*t, w, "wavelength_m", 0.0, kInf, true);
    p.x_start_m = r.number(*t, w, "x_start_m");
    p.x_end_m = r.number(*t, w, "x_end_m");
    if (p.x_start_m == p.x_end_m) r.fail(t->get("x_end_m"), w, "x_end_m", "must differ from x_start_m");
    opt(r, *t, w, "y_offset_m", p.y_offset_m);
    opt(r, *t, w, "phase_x_m", p.phase_x_m);
    opt(r, *t, w, "step_m", p.step_m, 1e-7, 1e-2);
  } else if (kind == "line") {
    r.check_keys(*t, w, {"kind", "start_m", "end_m", "width_m", "corner_radius_m"});
    p.kind = PathSpec::Kind::Line;
    p.points_m = {point3(r, s, *t, w, "start_m"), point3(r, s, *t, w, "end_m")};
    if ((p.points_m[0] - p.points_m[1]).norm() <= 0) r.fail(t->get("end_m"), w, "end_m", "must differ from start_m");
  } else if (kind == "polyline") {
    r.check_keys(*t, w, {"kind", "points_m", "width_m", "corner_radius_m"});
    p.kind = PathSpec::Kind::Polyline;
    const std::vector<vf::Vec3> points = r.points(*t, w, "points_m", 100000);
    for (std::size_t i = 0; i < points.size(); ++i) {
      p.points_m.push_back(points[i].cast<double>());
      check_in_plane(r, s, t->get("points_m")->as_array()->get(i), w, "points_m[" + std::to_string(i) + "]",
                     p.points_m.back());
    }
    if (p.points_m.size() < 2) r.fail(t->get("points_m"), w, "points_m", "needs at least 2 points");
  } else {
    r.check_keys(*t, w, {"kind", "radius_m", "pitch_m", "turns", "center_m", "z_start_m", "phase_deg", "step_m",
                         "width_m", "corner_radius_m"});
    p.kind = PathSpec::Kind::Helix;
    if (s.robot.planar)
      r.fail(t->get("kind"), w, "kind", "a \"helix\" rises out of the task plane z = 0; it needs [robot] planar = false");
    p.radius_m = r.number_in(*t, w, "radius_m", 0.0, kInf, true);
    p.pitch_m = r.number(*t, w, "pitch_m");
    if (p.pitch_m == 0) r.fail(t->get("pitch_m"), w, "pitch_m", "must not be 0 (a helix rises; a circle is a polyline)");
    p.turns = r.number(*t, w, "turns");
    if (p.turns == 0 || std::fabs(p.turns) > 100) r.fail(t->get("turns"), w, "turns", "must be non-zero, at most 100 either way");
    if (r.has(*t, "center_m")) p.helix_center_m = vec2(r, *t, w, "center_m");
    opt(r, *t, w, "z_start_m", p.z_start_m);
    opt(r, *t, w, "phase_deg", p.phase_deg, -360.0, 360.0);
    opt(r, *t, w, "step_m", p.step_m, 1e-7, 1e-2);
    const double length_m = std::hypot(2 * 3.14159265358979323846 * p.radius_m * p.turns, p.pitch_m * p.turns);
    if (length_m / p.step_m > 1e6) r.fail(t->get("turns"), w, "turns", "the helix would take over 1e6 samples of step_m");
  }
  opt_nonnegative(r, *t, w, "width_m", p.width_m);
  opt(r, *t, w, "corner_radius_m", p.corner_radius_m, 0.0, 0.1);
}

void read_task(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "task", "[task]", true);
  const char* w = "[task]";
  TaskSpec& k = s.task;
  const std::string kind = choice(r, *t, w, "kind", {"follow", "avoid", "position"}, "follow");
  r.check_keys(*t, w, {"kind", "start_m", "target_m", "along_path", "obstacle_center_m", "obstacle_radius_m",
                       "obstacle_clearance_m", "leave_threshold_m", "finish_tolerance_m"});
  k.kind = kind == "follow" ? TaskSpec::Kind::Follow : kind == "avoid" ? TaskSpec::Kind::Avoid : TaskSpec::Kind::Position;
  if (r.has(*t, "along_path")) {
    const toml::node* n = t->get("along_path");
    if (!n->is_boolean()) r.fail(n, w, "along_path", "expected true or false");
    k.along_path = n->as_boolean()->get();
  }
  k.start_m = point3(r, s, *t, w, "start_m");
  if (k.kind == TaskSpec::Kind::Position) k.target_m = point3(r, s, *t, w, "target_m");
  else if (r.has(*t, "target_m")) r.fail(t->get("target_m"), w, "target_m", "only a \"position\" task has a target");
  if (k.kind == TaskSpec::Kind::Avoid) {
    k.obstacle.center = vec2(r, *t, w, "obstacle_center_m");
    k.obstacle.radius_m = r.number_in(*t, w, "obstacle_radius_m", 0.0, kInf, true);
    opt_nonnegative(r, *t, w, "obstacle_clearance_m", k.obstacle_clearance_m);
    opt_positive(r, *t, w, "leave_threshold_m", k.leave_threshold_m);
  } else {
    for (const char* key : {"obstacle_center_m", "obstacle_radius_m", "obstacle_clearance_m", "leave_threshold_m"})
      if (r.has(*t, key)) r.fail(t->get(key), w, key, "only an \"avoid\" task has an obstacle");
  }
  opt_positive(r, *t, w, "finish_tolerance_m", k.finish_tolerance_m);
}

void read_controller(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "controller", "[controller]", true);
  const char* w = "[controller]";
  ControllerSpec& c = s.controller;
  r.check_keys(*t, w, {"loop", "fixture", "c", "c_tau", "k_d", "s1", "s2_s_per_m", "kappa_m_per_s", "v_max_m_per_s",
                       "target_m", "reached_tolerance_m", "vision_timeout_s", "servo", "tube_radius_m", "epsilon_m",
                       "shape_n", "cone_alpha_deg", "cone_start_m", "switch_radius_m", "positioning",
                       "vision_prediction", "fixture_hz", "switching", "lateral_accel_m_per_s2",
                       "curvature_lookahead_m", "stall_time_s"});
  (void)choice(r, *t, w, "loop", {"runtime"}, "runtime");
  c.loop = ControlLoop::Runtime;
  const std::string kind = choice(r, *t, w, "fixture",
                                  {"none", "curve", "target", "tube", "cone", "curve_then_target", "tube_then_cone"}, "curve");
  c.fixture = kind == "none" ? FixtureChoice::None
              : kind == "curve" ? FixtureChoice::CurveVision
              : kind == "target" ? FixtureChoice::Target
              : kind == "tube" ? FixtureChoice::Tube
              : kind == "cone" ? FixtureChoice::Cone
              : kind == "curve_then_target" ? FixtureChoice::CurveThenTarget
                                            : FixtureChoice::TubeThenCone;
  opt_param(r, *t, w, "tube_radius_m", vf::ParamKey::TubeRadius, c.tube_radius_m);
  opt_param(r, *t, w, "epsilon_m", vf::ParamKey::Epsilon, c.epsilon_m);
  opt_param(r, *t, w, "shape_n", vf::ParamKey::ShapeN, c.shape_n);
  opt_param(r, *t, w, "cone_alpha_deg", vf::ParamKey::ConeAlphaDeg, c.cone_alpha_deg);
  c.cone_start = s.task.start_m;
  if (r.has(*t, "cone_start_m")) {
    c.cone_start = position(r, s, *t, w, "cone_start_m", vf::ParamKey::ConeStart);
  }
  opt_param(r, *t, w, "switch_radius_m", vf::ParamKey::SwitchRadius, c.switch_radius_m);
  if (const toml::table* pt = r.table(*t, "positioning", "[controller.positioning]", false)) {
    const char* wp = "[controller.positioning]";
    r.check_keys(*pt, wp, {"sphere_radius_m", "scheme", "k_c", "reference_speed_m_per_s", "slow_radius_m",
                           "slow_floor_m_per_s", "slow_inside_sphere", "smoothing_samples"});
    PositioningChoice& p = c.positioning;
    opt_param(r, *pt, wp, "sphere_radius_m", vf::ParamKey::SphereRadius, p.sphere_radius_m);
    const std::string scheme = choice(r, *pt, wp, "scheme", {"free", "hard", "velocity", "acceleration"}, "hard");
    p.scheme = scheme == "free" ? vf::FineScheme::Free
               : scheme == "hard" ? vf::FineScheme::Hard
               : scheme == "velocity" ? vf::FineScheme::Velocity
                                      : vf::FineScheme::Acceleration;
    opt_param(r, *pt, wp, "k_c", vf::ParamKey::KC, p.k_c);
    opt_param(r, *pt, wp, "reference_speed_m_per_s", vf::ParamKey::ReferenceSpeed, p.reference_speed_m_per_s);
    opt_param(r, *pt, wp, "slow_radius_m", vf::ParamKey::SlowRadius, p.slow_radius_m);
    opt_param(r, *pt, wp, "slow_floor_m_per_s", vf::ParamKey::SlowFloor, p.slow_floor_m_per_s);
    p.slow_inside_sphere = r.boolean_or(*pt, wp, "slow_inside_sphere", p.slow_inside_sphere);
    opt_param(r, *pt, wp, "smoothing_samples", vf::ParamKey::SmoothingSamples, p.smoothing_samples);
  }
  const bool needs_target = c.fixture == FixtureChoice::Target || c.fixture == FixtureChoice::Cone ||
                            c.fixture == FixtureChoice::CurveThenTarget || c.fixture == FixtureChoice::TubeThenCone;
  opt_param(r, *t, w, "c", vf::ParamKey::C, c.c);
  opt_param(r, *t, w, "c_tau", vf::ParamKey::CTau, c.c_tau);
  opt_param(r, *t, w, "k_d", vf::ParamKey::KD, c.k_d);
  opt_param(r, *t, w, "s1", vf::ParamKey::S1, c.s1);
  opt_param(r, *t, w, "s2_s_per_m", vf::ParamKey::S2, c.s2);
  opt_param(r, *t, w, "kappa_m_per_s", vf::ParamKey::Kappa, c.kappa);
  opt_param(r, *t, w, "v_max_m_per_s", vf::ParamKey::VMax, c.v_max);
  if (r.has(*t, "target_m")) {
    c.target = position(r, s, *t, w, "target_m", vf::ParamKey::Target);
  } else if (s.task.kind == TaskSpec::Kind::Position) {
    c.target = s.task.target_m;
  }
  if (needs_target && s.task.kind != TaskSpec::Kind::Position && !r.has(*t, "target_m"))
    r.fail(t, w, "target_m", "the \"" + kind + "\" fixture needs target_m (or a \"position\" task)");
  opt_positive(r, *t, w, "reached_tolerance_m", c.reached_tolerance_m);
  opt_param(r, *t, w, "vision_timeout_s", vf::ParamKey::VisionTimeoutS, c.vision_timeout_s);
  if (r.has(*t, "fixture_hz")) {
    // The fixture stage runs every (tick_hz / fixture_hz)-th servo tick.
    c.fixture_hz = r.number_in(*t, w, "fixture_hz", 1.0, s.tick_hz);
    const double divisor = s.tick_hz / c.fixture_hz;
    const double whole = std::round(divisor);
    const vf::ParamInfo& row = vf::param_info(vf::ParamKey::FixtureRateDivisor);
    if (std::fabs(divisor - whole) > 1e-9 * divisor || whole < static_cast<double>(row.min) || whole > static_cast<double>(row.max)) {
      r.fail(t->get("fixture_hz"), w, "fixture_hz",
             "must be [scenario] tick_hz (" + std::to_string(s.tick_hz) + " Hz) divided by a whole number from " +
                 std::to_string(static_cast<int>(row.min)) + " to " + std::to_string(static_cast<int>(row.max)));
    }
  }
  c.vision_compensated = choice(r, *t, w, "vision_prediction", {"paper", "compensated"}, "paper") == "compensated";
  c.switch_by_progress = choice(r, *t, w, "switching", {"progress", "sphere"}, "progress") == "progress";
  opt_param(r, *t, w, "lateral_accel_m_per_s2", vf::ParamKey::LateralAccel, c.lateral_accel_m_per_s2);
  opt_param(r, *t, w, "curvature_lookahead_m", vf::ParamKey::CurvatureLookahead, c.curvature_lookahead_m);
  opt(r, *t, w, "stall_time_s", c.stall_time_s, 0.0, kMaxDuration_s);
  if (const toml::table* sv = r.table(*t, "servo", "[controller.servo]", false)) {
    const char* ws = "[controller.servo]";
    r.check_keys(*sv, ws, {"k_p_N_per_m", "k_v_N_s_per_m", "velocity_filter_hz"});
    opt_param(r, *sv, ws, "k_p_N_per_m", vf::ParamKey::ServoKp, c.servo.k_p_N_per_m);
    opt_param(r, *sv, ws, "k_v_N_s_per_m", vf::ParamKey::ServoKv, c.servo.k_v_N_s_per_m);
    opt_positive(r, *sv, ws, "velocity_filter_hz", c.servo.velocity_filter_hz);
  }
}

void read_robot(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "robot", "[robot]", false);
  if (t == nullptr) return;
  const char* w = "[robot]";
  r.check_keys(*t, w, {"mass_kg", "damping_N_s_per_m", "motor_constant_N_m_per_A", "peak_current_A", "lead_m",
                       "screw_efficiency", "coulomb_friction_N", "static_friction_N", "backlash_m", "encoder_counts_per_m", "travel_m",
                       "compliance_m_per_N", "flex_time_constant_s", "planar"});
  // The same axis parameters for x, y and z: the paper's stages are alike.
  AxisParams a = s.robot.axes[0];
  opt_positive(r, *t, w, "mass_kg", a.mass_kg);
  opt_positive(r, *t, w, "damping_N_s_per_m", a.damping_N_s_per_m);
  opt_positive(r, *t, w, "motor_constant_N_m_per_A", a.motor_constant_N_m_per_A);
  opt_positive(r, *t, w, "peak_current_A", a.peak_current_A);
  opt_positive(r, *t, w, "lead_m", a.lead_m);
  opt(r, *t, w, "screw_efficiency", a.screw_efficiency, 0.0, 1.0, true);
  opt_nonnegative(r, *t, w, "coulomb_friction_N", a.coulomb_friction_N);
  opt_nonnegative(r, *t, w, "static_friction_N", a.static_friction_N);
  opt_nonnegative(r, *t, w, "backlash_m", a.backlash_m);
  opt_param(r, *t, w, "encoder_counts_per_m", vf::ParamKey::CountsPerM, a.encoder_counts_per_m);
  opt_positive(r, *t, w, "travel_m", a.travel_m);
  s.robot.axes = {a, a, a};
  opt_nonnegative(r, *t, w, "compliance_m_per_N", s.robot.compliance_m_per_N);
  opt_nonnegative(r, *t, w, "flex_time_constant_s", s.robot.flex_time_constant_s);
  if (r.has(*t, "planar")) {
    const toml::node* n = t->get("planar");
    if (!n->is_boolean()) r.fail(n, w, "planar", "expected true or false");
    s.robot.planar = n->as_boolean()->get();
  }
}

void read_force_sensor(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "force_sensor", "[force_sensor]", false);
  if (t == nullptr) return;
  const char* w = "[force_sensor]";
  ForceSensorParams& f = s.force_sensor;
  r.check_keys(*t, w, {"resolution_N", "torque_resolution_N_m", "adc_bits", "noise_rms_counts", "bias_rms_counts",
                       "bias_drift_counts_per_sqrt_s", "mount_rotation_deg"});
  opt_positive(r, *t, w, "resolution_N", f.force_resolution_N);
  opt_positive(r, *t, w, "torque_resolution_N_m", f.torque_resolution_N_m);
  if (r.has(*t, "adc_bits")) {
    const std::int64_t bits = r.integer(*t, w, "adc_bits");
    if (bits < 8 || bits > 24) r.fail(t->get("adc_bits"), w, "adc_bits", "must be in [8, 24]");
    f.adc_bits = static_cast<int>(bits);
  }
  opt_nonnegative(r, *t, w, "noise_rms_counts", f.noise_rms_counts);
  opt_nonnegative(r, *t, w, "bias_rms_counts", f.bias_rms_counts);
  opt_nonnegative(r, *t, w, "bias_drift_counts_per_sqrt_s", f.bias_drift_counts_per_sqrt_s);
  opt(r, *t, w, "mount_rotation_deg", f.mount_rotation_deg, -360.0, 360.0);
}

void read_camera(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "camera", "[camera]", false);
  if (t == nullptr) return;
  const char* w = "[camera]";
  CameraParams& c = s.camera;
  r.check_keys(*t, w, {"pixel_footprint_m", "width_px", "height_px", "frame_rate_hz", "latency_s", "rotation_deg",
                       "mark_offset_px", "point_noise_px", "tangent_noise_rad", "edge_noise_px",
                       "dropout_probability", "image"});
  opt_positive(r, *t, w, "pixel_footprint_m", c.pixel_footprint_m);
  for (const char* key : {"width_px", "height_px"}) {
    if (!r.has(*t, key)) continue;
    const std::int64_t v = r.integer(*t, w, key);
    if (v < 16 || v > 100000) r.fail(t->get(key), w, key, "must be in [16, 100000]");
    (std::string_view(key) == "width_px" ? c.width_px : c.height_px) = static_cast<int>(v);
  }
  opt(r, *t, w, "frame_rate_hz", c.frame_rate_hz, 1.0, 10000.0);
  opt_nonnegative(r, *t, w, "latency_s", c.latency_s);
  opt(r, *t, w, "rotation_deg", c.rotation_deg, -360.0, 360.0);
  if (r.has(*t, "mark_offset_px")) c.mark_offset_px = vec2(r, *t, w, "mark_offset_px");
  opt_nonnegative(r, *t, w, "point_noise_px", c.point_noise_px);
  opt_nonnegative(r, *t, w, "tangent_noise_rad", c.tangent_noise_rad);
  opt_nonnegative(r, *t, w, "edge_noise_px", c.edge_noise_px);
  opt(r, *t, w, "dropout_probability", c.dropout_probability, 0.0, 1.0, false);
  if (c.dropout_probability >= 1.0)
    r.fail(t->get("dropout_probability"), w, "dropout_probability", "must be < 1 (no frame would ever arrive)");
}

void read_operator(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "operator", "[operator]", true);
  const char* w = "[operator]";
  OperatorSpec& o = s.op;
  const std::string kind = choice(r, *t, w, "kind", {"human", "autonomous"}, "human");
  if (kind == "autonomous") {
    r.check_keys(*t, w, {"kind", "force_N"});
    o.kind = OperatorSpec::Kind::Autonomous;
    opt_positive(r, *t, w, "force_N", o.autonomous_force_N);
    return;
  }
  o.kind = OperatorSpec::Kind::Human;
  OperatorParams& h = o.human;
  r.check_keys(*t, w, {"kind", "preferred_speed_m_per_s", "reaction_delay_s", "anticipation", "power_law_gain",
                       "comfort_error_m", "correction_rate_per_s", "correction_damping_s",
                       "correction_integral_per_s", "max_force_N", "tremor_rms_N", "tremor_frequency_hz",
                       "tremor_bandwidth_hz", "drift_rms_N", "drift_time_constant_s", "approach_time_s",
                       "probe_force_N", "probe_period_s", "noise_reference_force_N", "noise_floor_N", "visual_resolution_m", "min_push_N", "search_pulse_s",
                       "search_period_s", "subject_cv", "trial_cv"});
  // Vernier acuity on the magnified monitor image: a fifth of a pixel.
  h.visual_resolution_m = 0.2 * s.camera.pixel_footprint_m;
  opt_positive(r, *t, w, "visual_resolution_m", h.visual_resolution_m);
  opt_nonnegative(r, *t, w, "min_push_N", h.min_push_N);
  opt_nonnegative(r, *t, w, "noise_reference_force_N", h.noise_reference_force_N);
  opt_nonnegative(r, *t, w, "noise_floor_N", h.noise_floor_N);
  opt_positive(r, *t, w, "search_pulse_s", h.search_pulse_s);
  opt_positive(r, *t, w, "search_period_s", h.search_period_s);
  opt_positive(r, *t, w, "preferred_speed_m_per_s", h.preferred_speed_m_per_s);
  opt(r, *t, w, "reaction_delay_s", h.reaction_delay_s, 0.0, 2.0);
  opt(r, *t, w, "anticipation", h.anticipation, 0.0, 1.0);
  opt_positive(r, *t, w, "power_law_gain", h.power_law_gain);
  opt_positive(r, *t, w, "comfort_error_m", h.comfort_error_m);
  opt_nonnegative(r, *t, w, "correction_rate_per_s", h.correction_rate_per_s);
  opt_nonnegative(r, *t, w, "correction_damping_s", h.correction_damping_s);
  opt_nonnegative(r, *t, w, "correction_integral_per_s", h.correction_integral_per_s);
  opt_positive(r, *t, w, "max_force_N", h.max_force_N);
  opt_nonnegative(r, *t, w, "tremor_rms_N", h.tremor_rms_N);
  opt(r, *t, w, "tremor_frequency_hz", h.tremor_frequency_hz, 8.0, 12.0);
  opt(r, *t, w, "tremor_bandwidth_hz", h.tremor_bandwidth_hz, 0.5, 8.0);
  opt_nonnegative(r, *t, w, "drift_rms_N", h.drift_rms_N);
  opt_positive(r, *t, w, "drift_time_constant_s", h.drift_time_constant_s);
  opt_positive(r, *t, w, "approach_time_s", h.approach_time_s);
  opt_nonnegative(r, *t, w, "probe_force_N", h.probe_force_N);
  opt_positive(r, *t, w, "probe_period_s", h.probe_period_s);
  opt(r, *t, w, "subject_cv", h.subject_cv, 0.0, 1.0);
  opt(r, *t, w, "trial_cv", h.trial_cv, 0.0, 1.0);
}

void read_study(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "study", "[study]", false);
  if (t == nullptr) return;
  const char* w = "[study]";
  r.check_keys(*t, w, {"subjects", "trials", "sweep", "values"});
  for (const char* key : {"subjects", "trials"}) {
    if (!r.has(*t, key)) continue;
    const std::int64_t v = r.integer(*t, w, key);
    if (v < 1 || v > 1000) r.fail(t->get(key), w, key, "must be in [1, 1000]");
    (std::string_view(key) == "subjects" ? s.study.subjects : s.study.trials) = static_cast<int>(v);
  }
  if (r.has(*t, "sweep") != r.has(*t, "values"))
    r.fail(t, w, r.has(*t, "sweep") ? "values" : "sweep", "\"sweep\" and \"values\" go together");
  if (r.has(*t, "sweep")) {
    s.study.sweep_key = r.string(*t, w, "sweep");
    const toml::array* a = t->get("values")->as_array();
    if (a == nullptr || a->empty()) r.fail(t->get("values"), w, "values", "expected a non-empty array of numbers");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& n = *a->get(i);
      double v = 0;
      if (const auto* in = n.as_integer()) v = static_cast<double>(in->get());
      else if (const auto* f = n.as_floating_point()) v = f->get();
      else r.fail(&n, w, "values", "element " + std::to_string(i) + " is not a number");
      s.study.sweep_values.push_back(v);
    }
    Scenario probe = s;  // check the key and every value now, not half-way through a study
    for (double v : s.study.sweep_values) apply_sweep(probe, s.study.sweep_key, v, r.path() + ": [study].sweep");
  }
}

// [[paper.ordering]]: metric, and one of order (labels, lowest first),
// lowest (a label) or below (a scenario name).
void read_paper_orderings(const TomlReader& r, const toml::table& paper, Scenario& s) {
  const toml::node* node = paper.get("ordering");
  if (node == nullptr) return;
  const toml::array* a = node->as_array();
  if (a == nullptr) r.fail(node, "[paper]", "ordering", "expected [[paper.ordering]] tables");
  const std::vector<std::string> metrics = known_metrics();
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string w = "[[paper.ordering]] #" + std::to_string(i + 1);
    const toml::table* t = a->get(i)->as_table();
    if (t == nullptr) r.fail(a->get(i), w, "", "expected a table");
    r.check_keys(*t, w, {"metric", "order", "lowest", "below"});
    PaperOrdering o;
    o.metric = r.string(*t, w, "metric");
    if (std::find(metrics.begin(), metrics.end(), o.metric) == metrics.end())
      r.fail(t->get("metric"), w, "metric", "unknown metric \"" + o.metric + "\"");
    const int forms = (r.has(*t, "order") ? 1 : 0) + (r.has(*t, "lowest") ? 1 : 0) + (r.has(*t, "below") ? 1 : 0);
    if (forms != 1) r.fail(t, w, "order", "give exactly one of order, lowest, below");
    if (r.has(*t, "order")) {
      const toml::array* labels = t->get("order")->as_array();
      if (labels == nullptr || labels->size() < 2) r.fail(t->get("order"), w, "order", "expected at least two condition labels");
      for (std::size_t k = 0; k < labels->size(); ++k) {
        const auto* label = labels->get(k)->as_string();
        if (label == nullptr) r.fail(labels->get(k), w, "order", "element " + std::to_string(k) + " is not a string");
        o.order.push_back(label->get());
      }
    }
    if (r.has(*t, "lowest")) o.lowest = r.string(*t, w, "lowest");
    if (r.has(*t, "below")) o.below = r.string(*t, w, "below");
    s.paper_orderings.push_back(o);
  }
}

void read_paper(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "paper", "[paper]", false);
  if (t == nullptr) return;
  r.check_keys(*t, "[paper]", {"row", "ordering"});
  read_paper_orderings(r, *t, s);
  const toml::node* rows = t->get("row");
  if (rows == nullptr) return;
  const toml::array* a = rows->as_array();
  if (a == nullptr) r.fail(rows, "[paper]", "row", "expected [[paper.row]] tables");
  const std::vector<std::string> metrics = known_metrics();
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string w = "[[paper.row]] #" + std::to_string(i + 1);
    const toml::table* row = a->get(i)->as_table();
    if (row == nullptr) r.fail(a->get(i), w, "", "expected a table");
    PaperRow pr;
    for (const auto& [k, v] : *row) {
      const std::string key(k.str());
      if (key == "condition") {
        if (const auto* str = v.as_string()) pr.condition = str->get();
        else if (const auto* f = v.as_floating_point()) { std::ostringstream o; o << f->get(); pr.condition = o.str(); }
        else if (const auto* in = v.as_integer()) pr.condition = std::to_string(in->get());
        else r.fail(&v, w, key, "expected a string or a number");
        continue;
      }
      if (std::find(metrics.begin(), metrics.end(), key) == metrics.end()) {
        std::string list;
        for (const auto& m : metrics) list += (list.empty() ? "" : ", ") + m;
        r.fail(&v, w, key, "unknown metric (known: condition, " + list + ")");
      }
      if (const auto* bound = v.as_string()) {
        // "< 0.4": the paper's "less than 0.4 pixel".
        const std::string text = bound->get();
        char* end = nullptr;
        const double x = text.size() > 1 && text[0] == '<' ? std::strtod(text.c_str() + 1, &end) : std::nan("");
        if (end == nullptr || *end != '\0' || !std::isfinite(x))
          r.fail(&v, w, key, "expected a number, or a bound as \"< number\"");
        pr.upper_bounds[key] = x;
        continue;
      }
      pr.metrics[key] = r.number(*row, w, key);
    }
    s.paper.push_back(pr);
  }
}

void read_output(const TomlReader& r, Scenario& s) {
  const toml::table* t = r.table(r.root(), "output", "[output]", false);
  if (t == nullptr) return;
  const char* w = "[output]";
  r.check_keys(*t, w, {"trace", "plots"});
  const std::string trace = choice(r, *t, w, "trace", {"all", "first", "none"}, "first");
  s.output.trace = trace == "all" ? OutputSpec::Trace::All : trace == "first" ? OutputSpec::Trace::First : OutputSpec::Trace::None;
  if (r.has(*t, "plots")) {
    const toml::node* n = t->get("plots");
    if (!n->is_boolean()) r.fail(n, w, "plots", "expected true or false");
    s.output.plots = n->as_boolean()->get();
  }
}

// What a non-planar scenario ([robot] planar = false) cannot have: the
// models that see or act only in the task plane.
void check_out_of_plane(const TomlReader& r, const Scenario& s) {
  if (s.robot.planar) return;
  auto at = [&](const char* table, const char* key) -> const toml::node* {
    const toml::node* t = r.root().get(table);
    const toml::node* n = t != nullptr && t->is_table() ? t->as_table()->get(key) : nullptr;
    return n != nullptr ? n : t;
  };
  const std::string off = "[robot] planar = false, and ";
  if (s.controller.fixture == FixtureChoice::CurveVision)
    r.fail(at("controller", "fixture"), "[controller]", "fixture",
           off + "\"curve\" follows the camera's view of the path, which is planar: use a path mode (\"tube\", "
                 "\"cone\", \"target\", \"curve_then_target\", \"tube_then_cone\" or \"none\")");
  if (s.image_camera.kind == CameraKind::Image)
    r.fail(at("scenario", "camera"), "[scenario]", "camera", off + "\"image\" renders the task plane: use \"model\"");
  if (s.op.kind == OperatorSpec::Kind::Human)
    r.fail(at("operator", "kind"), "[operator]", "kind",
           off + "the human model sees, plans and corrects in the task plane: use kind = \"autonomous\"");
  if (s.task.kind == TaskSpec::Kind::Avoid)
    r.fail(at("task", "kind"), "[task]", "kind", off + "an \"avoid\" task's obstacle is a circle of the task plane");
}

}  // namespace

Curve PathSpec::build() const {
  switch (kind) {
    case Kind::Sine: return Curve::sine(amplitude_m, wavelength_m, x_start_m, x_end_m, y_offset_m, phase_x_m, step_m);
    case Kind::Line: return Curve::line(points_m.at(0), points_m.at(1));
    case Kind::Polyline: return Curve::spatial(points_m);
    case Kind::Helix:
      return Curve::helix(radius_m, pitch_m, turns, helix_center_m, z_start_m, phase_deg * 3.14159265358979323846 / 180.0,
                          step_m);
  }
  return Curve();
}

Scenario load_scenario(const std::string& path) {
  TomlReader r(path);
  r.check_keys(r.root(), "(top level)", {"scenario", "path", "task", "controller", "robot", "force_sensor", "camera",
                                          "operator", "study", "paper", "output"});
  Scenario s;
  s.file = path;
  read_scenario_table(r, s);
  read_robot(r, s);  // [robot] planar decides whether points may leave the plane z = 0
  read_path(r, s);
  read_task(r, s);
  read_controller(r, s);
  read_force_sensor(r, s);
  read_camera(r, s);
  read_image_camera(r, s);
  read_operator(r, s);
  read_study(r, s);
  read_paper(r, s);
  read_output(r, s);
  check_out_of_plane(r, s);
  return s;
}

namespace {
// The sweepable keys: a fixed table of function pointers (no heap, no static
// initialisation order to worry about).
struct SweepKey {
  const char* key;
  double lo, hi;  // unless `row` is a parameter of the core: then its row's range
  double& (*field)(Scenario&);
  vf::ParamKey row = vf::ParamKey::Kind;
};
constexpr SweepKey kSweepKeys[] = {
    {"controller.c_tau", 0.0, 0.0, [](Scenario& s) -> double& { return s.controller.c_tau; }, vf::ParamKey::CTau},
    {"controller.k_d", 0.0, 0.0, [](Scenario& s) -> double& { return s.controller.k_d; }, vf::ParamKey::KD},
    {"controller.v_max_m_per_s", 0.0, 0.0, [](Scenario& s) -> double& { return s.controller.v_max; },
     vf::ParamKey::VMax},
    {"operator.preferred_speed_m_per_s", 1e-9, 1e9,
     [](Scenario& s) -> double& { return s.op.human.preferred_speed_m_per_s; }},
    {"camera.point_noise_px", 0.0, 100.0, [](Scenario& s) -> double& { return s.camera.point_noise_px; }},
    {"camera.latency_s", 0.0, 10.0, [](Scenario& s) -> double& { return s.camera.latency_s; }},
    // 0 free, 1 hard, 2 velocity, 3 acceleration (vf::FineScheme order).
    {"controller.positioning.scheme", 0.0, 3.0, [](Scenario& s) -> double& { return s.fine_scheme_index; }},
};
}  // namespace

std::vector<std::string> sweepable_keys() {
  std::vector<std::string> out;
  for (const auto& k : kSweepKeys) out.emplace_back(k.key);
  return out;
}

void apply_sweep(Scenario& s, const std::string& key, double value, const std::string& where) {
  for (const auto& k : kSweepKeys) {
    if (key != k.key) continue;
    if (k.row != vf::ParamKey::Kind) {
      const vf::ParamInfo& p = vf::param_info(k.row);
      if (!(std::fabs(value) <= 3.4e38) || !vf::param_ok(p, static_cast<vf::Real>(value))) {
        std::ostringstream msg;
        msg << where << ": value " << value << " for " << key << " is out of range: " << p.name << " " << p.problem;
        throw ConfigError(msg.str());
      }
    } else if (!(value >= k.lo && value <= k.hi)) {
      std::ostringstream msg;
      msg << where << ": value " << value << " for " << key << " is out of range [" << k.lo << ", " << k.hi << "]";
      throw ConfigError(msg.str());
    }
    k.field(s) = value;
    if (key == "controller.positioning.scheme") {
      const double i = std::round(value);
      if (i != value) throw ConfigError(where + ": controller.positioning.scheme takes 0 (free), 1 (hard), 2 (velocity) or 3 (acceleration)");
      s.controller.positioning.scheme = static_cast<vf::FineScheme>(static_cast<int>(i));
    }
    return;
  }
  std::string list;
  for (const auto& k : kSweepKeys) list += (list.empty() ? "" : ", ") + std::string(k.key);
  throw ConfigError(where + ": cannot sweep \"" + key + "\" (sweepable: " + list + ")");
}

std::vector<std::string> known_metrics() {
  return {"mean_error_px", "max_error_px", "mean_error_m", "time_s", "avoidance_time_s", "path_time_s",
          "mean_error_px_no_reversals", "true_mean_error_px", "time_after_switch_s", "late_mean_error_px"};
}

}  // namespace vfsim::world
