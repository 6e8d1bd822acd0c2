#pragma once
// The controller the world runs in lock-step, as the world sees it: the
// scenario's [controller] table with the installation's calibration
// (ControllerSpec), and the firmware under test (ControllerUnderTest: the
// runtime in process, runtime_controller.hpp, or over serial links, hil.hpp).
// The world talks to it only in device terms: encoder counts and ADC codes
// in, image measurements in, PWM duties out.
#include "vfsim/world/camera.hpp"
#include "vfsim/world/force_sensor.hpp"

#include "vf/fixture.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vfsim::world {

enum class FixtureChoice : std::uint8_t {
  None,            // isotropic admittance, v = c f
  CurveVision,     // reference curve from the tracker, eqs. (12)-(13) (the paper's way)
  Target,          // reference target, eq. (7), with the switching sphere of II-B2
  Tube,            // eqs. (19)-(21) about the path in the base frame
  Cone,            // eqs. (22)-(30)
  CurveThenTarget, // task: the path, then the target at a sphere S(mu) (II-B3, III-G1)
  TubeThenCone,    // task: the tube, then a cone built from it (II-C3, III-G2)
};

// The part of II-B2 the target, cone and task fixtures use near the target.
struct PositioningChoice {
  double sphere_radius_m = 0;      // rho; 0: no fine-positioning switch
  vf::FineScheme scheme = vf::FineScheme::Hard;
  double k_c = 5;                  // 1/s, eq. (17)
  double reference_speed_m_per_s = 0;  // eq. (18)
  double slow_radius_m = 0;        // III-A velocity reduction: 10 mm ...
  double slow_floor_m_per_s = 1e-4;    // ... down to 0.1 mm/s
  bool slow_inside_sphere = true;      // free, hard: the reduction also inside S
  int smoothing_samples = 5;
};

struct ServoSpec {
  double k_p_N_per_m = 2.0e5;
  double k_v_N_s_per_m = 1500.0;
  double velocity_filter_hz = 150.0;  // encoder velocity estimate
};

// [controller] loop: the firmware's runtime tick through the sim board's
// memory drivers (boards/sim) is the one control loop.
enum class ControlLoop : std::uint8_t {
  Runtime,
};

// kappa and v_max at or above this: no knee, no clamp (the core's infinity).
constexpr double kNoLimit = 1e9;

struct ControllerSpec {
  ControlLoop loop = ControlLoop::Runtime;
  FixtureChoice fixture = FixtureChoice::CurveVision;
  double c = 1.0;                 // (m/s)/N
  double c_tau = 0.0;
  double k_d = 1000.0;            // 1/m
  double s1 = 1.0;
  double s2 = 0.0;                // s/m
  double kappa = kNoLimit;        // m/s
  double v_max = kNoLimit;        // m/s
  Vec3d target = Vec3d::Zero();   // m
  double reached_tolerance_m = 5e-6;
  // Path-based fixtures (Tube, tasks): the path in the base frame, and tubes and cones.
  std::vector<Vec3d> path_m;
  double tube_radius_m = 0;       // 0: half the printed width
  double epsilon_m = 0;           // 0: a quarter of the radius (III-F)
  int shape_n = 1;                // n of eqs. (19) and (28)
  double cone_alpha_deg = 8.13;   // III-F: 10 mm base over 70 mm
  Vec3d cone_start = Vec3d::Zero();
  double switch_radius_m = 0.010; // tasks: mu of S(mu) (III-G: 10 mm)
  PositioningChoice positioning;
  ServoSpec servo;
  // What the controller knows of its devices (its calibration).
  std::array<double, 3> counts_per_m{2e6, 2e6, 2e6};
  std::array<double, 3> peak_force_N{500, 500, 500};
  Mat6d force_calibration = Mat6d::Identity();
  std::int32_t force_zero_code = 2048;
  Eigen::Matrix3d force_sensor_to_base = Eigen::Matrix3d::Identity();
  CameraParams camera;            // the tracker's camera (footprint, rotation, mark)
  double vision_timeout_s = 0.5;  // older measurements stop guidance (a fault)
  // Runtime loop: the reference and fixture stages' rate, a divisor of the
  // servo's tick_hz (the paper's 100 Hz); 0 runs them at every tick.
  double fixture_hz = 0;
  // Runtime loop, vision fixture only: false is the paper's scheme,
  // true the runtime's latency compensation and curvature feed-forward
  // (vf::runtime::VisionPrediction). Scenarios reproduce the paper, so false
  // unless [controller] vision_prediction = "compensated".
  bool vision_compensated = false;
  // Path-following tasks switch by progress (vf::AdvanceKind::SphereOnPath)
  // at target_s_m, the target's arc length on path_m; false: the paper's
  // pure sphere ([controller] switching = "sphere").
  bool switch_by_progress = true;
  double target_s_m = 0;
  // Slowing for curvature (vf/curvature_speed.hpp); 0: off. At 0.05 m/s^2 it
  // binds below the 10 mm/s saturation only where k > 500 /m (an arc tighter
  // than 2 mm: the rounded corners of a polyline); every shipped scenario
  // keeps its result bit for bit.
  double lateral_accel_m_per_s2 = 0.05;
  double curvature_lookahead_m = 2e-3;
  // No silent stall (vf/progress_monitor.hpp): the notice after this long
  // without progress; 0: off.
  double stall_time_s = 10.0;
  double stall_progress_m = 0.5e-3;  // smaller gains are no progress (calibrated: at most 5% of the path)
};

struct ControllerInput {
  double t_s = 0;
  std::array<std::int64_t, 3> counts{};
  AdcCodes force_codes{};
  bool force_saturated = false;
  bool taring = false;                 // operator hands off: collect the bias
  bool new_measurement = false;
  ImageMeasurement measurement;      // valid when new_measurement
  // --tracker process (tracker_process.hpp): the frames vftrack answered
  // with, for the firmware's host link as they came over the pty.
  const std::vector<std::uint8_t>* link_bytes = nullptr;
};

// What a controller reports each tick (the content of its telemetry).
struct ControllerState {
  Vec3d x_a = Vec3d::Zero();           // from the encoders, m
  Vec3d f = Vec3d::Zero();             // handle force, base frame, N
  Vec3d v_cmd = Vec3d::Zero();         // fixture output, m/s
  Vec3d x_d = Vec3d::Zero();           // servo set-point, m
  Vec3d v_est = Vec3d::Zero();
  std::array<double, 3> duty{};
  Vec3d error = Vec3d::Zero();         // e from the tracker (base frame), m
  double vision_error_px = 0;
  double c_tau_eff = 1;
  vf::Mode mode = vf::Mode::Isotropic;
  bool have_vision = false;
  bool target_reached = false;
  bool fine_engaged = false;           // inside the switching sphere
  std::uint8_t task_segment = 0;
  std::uint32_t faults = 0;            // latched, bit i = vf::safety fault i
  bool stalled = false;                // the runtime's no-progress notice (vf/progress_monitor.hpp)
};

class ControllerUnderTest {
 public:
  virtual ~ControllerUnderTest() = default;
  virtual const ControllerState& step(const ControllerInput& in, double dt_s) = 0;
  // SHA-256 of the bytes the controller sent on its host link (its
  // telemetry stream); empty when it has no link.
  virtual std::string telemetry_sha256() { return ""; }
  // Whether the world should hold the axes (motor brake engaged).
  virtual bool brake() const { return false; }
};

// The vfcore fixture configuration a ControllerSpec describes (the in-process
// runtime and the HIL firmware run the same fixture).
vf::FixtureConfig make_fixture_config(const ControllerSpec& cfg);
// The world's dense path thinned into a core path buffer.
void fill_path(vf::Path& path, const std::vector<Vec3d>& vertices);


}  // namespace vfsim::world
