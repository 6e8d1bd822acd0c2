#pragma once
// The controller the world runs in lock-step. The world talks to it only in
// device terms: encoder counts and ADC codes in, tracker measurements in,
// PWM duties out, so that the firmware's runtime tick (issue 4) can take the
// place of InterimController through the host board's HAL.
//
// InterimController is the stand-in until that tick exists: sensing (counts to
// metres, codes to newtons with tare), the fixture step of vfcore (the paper's
// way: the tracker's tangent and offset act directly as delta_p and e), and a
// PD + velocity feed-forward joint servo with the structure of eq. (16).
#include "vfsim/world/camera.hpp"
#include "vfsim/world/force_sensor.hpp"

#include "vf/fixture.hpp"

#include <array>
#include <cstdint>

namespace vfsim::world {

enum class FixtureChoice : std::uint8_t {
  None,         // isotropic admittance, v = c f
  CurveVision,  // reference curve from the tracker, eqs. (12)-(13)
  Target,       // reference target, eq. (7)
};

struct ServoGains {
  double k_p_N_per_m = 2.0e5;
  double k_v_N_s_per_m = 1500.0;
  double velocity_filter_hz = 150.0;  // encoder velocity estimate
};

struct ControllerConfig {
  FixtureChoice fixture = FixtureChoice::CurveVision;
  double c = 1.0;                 // (m/s)/N
  double c_tau = 0.0;
  double k_d = 1000.0;            // 1/m
  double s1 = 1.0;
  double s2 = 0.0;                // s/m
  double kappa = 1e9;             // m/s
  double v_max = 1e9;             // m/s
  Vec3d target = Vec3d::Zero();   // m
  double reached_tolerance_m = 5e-6;
  ServoGains servo;
  // What the controller knows of its devices (its calibration).
  std::array<double, 3> counts_per_m{2e6, 2e6, 2e6};
  std::array<double, 3> peak_force_N{500, 500, 500};
  Mat6d force_calibration = Mat6d::Identity();
  std::int32_t force_zero_code = 2048;
  Eigen::Matrix3d force_sensor_to_base = Eigen::Matrix3d::Identity();
  double camera_footprint_m = 0.066e-3;
  double camera_rotation_deg = 0.0;
  double vision_timeout_s = 0.5;  // older measurements stop guidance (a fault)
};

struct ControllerInput {
  double t_s = 0;
  std::array<std::int64_t, 3> counts{};
  AdcCodes force_codes{};
  bool force_saturated = false;
  bool taring = false;                 // operator hands off: collect the bias
  bool new_measurement = false;
  TrackerMeasurement measurement;      // valid when new_measurement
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
  std::uint32_t faults = 0;            // bit set, see kFault*
};

constexpr std::uint32_t kFaultVisionLost = 1u << 0;
constexpr std::uint32_t kFaultForceSaturated = 1u << 1;
constexpr std::uint32_t kFaultPwmSaturated = 1u << 2;

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const ControllerState& step(const ControllerInput& in, double dt_s) = 0;
};

class InterimController final : public Controller {
 public:
  explicit InterimController(const ControllerConfig& cfg);
  const ControllerState& step(const ControllerInput& in, double dt_s) override;

 private:
  ControllerConfig cfg_;
  ControllerState st_;
  bool initialised_ = false;
  Vec3d x_prev_ = Vec3d::Zero();
  Vec6d tare_sum_ = Vec6d::Zero();
  std::uint32_t tare_n_ = 0;
  Vec6d tare_codes_ = Vec6d::Zero();
  double last_vision_s_ = -1e9;
  Vec2d e_vision_ = Vec2d::Zero();
  Vec2d t_vision_ = Vec2d::UnitX();
  vf::FixtureConfig fixture_cfg_;
  double filter_dt_s_ = -1;
  double filter_alpha_ = 0;
};

}  // namespace vfsim::world
