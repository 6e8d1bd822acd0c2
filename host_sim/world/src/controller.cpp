#include "vfsim/world/controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vfsim::world {

namespace {
vf::Vec3 to_core(const Vec3d& v) { return v.cast<vf::Real>(); }
Vec3d from_core(const vf::Vec3& v) { return v.cast<double>(); }
vf::Real real(double x) { return static_cast<vf::Real>(x); }
vf::Real limit(double x) { return x >= kNoLimit ? vf::kInfinity : real(x); }
}  // namespace

namespace {
vf::PositioningConfig positioning_config(const ControllerConfig& c) {
  vf::PositioningConfig p;
  p.sphere_radius_m = real(c.positioning.sphere_radius_m);
  p.scheme = c.positioning.scheme;
  p.k_c = real(c.positioning.k_c);
  p.reference_speed_mps = real(c.positioning.reference_speed_m_per_s);
  p.slow_radius_m = real(c.positioning.slow_radius_m);
  p.slow_floor_mps = real(c.positioning.slow_floor_m_per_s);
  p.slow_inside_sphere = c.positioning.slow_inside_sphere;
  p.tolerance_m = real(c.reached_tolerance_m);
  p.smoothing_samples = static_cast<std::uint16_t>(c.positioning.smoothing_samples);
  return p;
}
}  // namespace

vf::FixtureConfig make_fixture_config(const ControllerConfig& cfg) {
  vf::FixtureConfig f;
  f.admittance = vf::Admittance{real(cfg.c), real(cfg.c_tau)};
  f.scaling = vf::Scaling{real(cfg.s1), real(cfg.s2), limit(cfg.kappa), limit(cfg.v_max)};
  f.k_d = real(cfg.k_d);
  f.target = to_core(cfg.target);
  f.tube.radius_m = real(cfg.tube_radius_m);
  f.tube.epsilon_m = real(cfg.epsilon_m > 0 ? cfg.epsilon_m : cfg.tube_radius_m / 4);
  f.tube.n = cfg.shape_n;
  f.cone.start = to_core(cfg.cone_start);
  f.cone.alpha_deg = real(cfg.cone_alpha_deg);
  f.cone.epsilon_m = real(cfg.epsilon_m > 0 ? cfg.epsilon_m : 0.0005);
  f.cone.n = cfg.shape_n;
  f.positioning = positioning_config(cfg);
  f.curvature_speed.lateral_accel_mps2 = real(cfg.lateral_accel_m_per_s2);
  f.curvature_speed.lookahead_m = real(cfg.curvature_lookahead_m);
  switch (cfg.fixture) {
    case FixtureChoice::None: f.kind = vf::FixtureKind::None; break;
    case FixtureChoice::CurveVision: f.kind = vf::FixtureKind::None; break;  // stepped by hand below
    case FixtureChoice::Target: f.kind = vf::FixtureKind::Target; break;
    case FixtureChoice::Tube: f.kind = vf::FixtureKind::Tube; break;
    case FixtureChoice::Cone: f.kind = vf::FixtureKind::Cone; break;
    case FixtureChoice::CurveThenTarget:
    case FixtureChoice::TubeThenCone: {
      f.kind = vf::FixtureKind::Task;
      const bool tube = cfg.fixture == FixtureChoice::TubeThenCone;
      vf::TaskSegment& a = f.task.segments[0];
      a.kind = tube ? vf::FixtureKind::Tube : vf::FixtureKind::Curve;
      a.c_tau = real(cfg.c_tau);
      a.k_d = real(cfg.k_d);
      a.tube = f.tube;
      a.advance.kind = cfg.switch_by_progress ? vf::AdvanceKind::SphereOnPath : vf::AdvanceKind::Sphere;
      a.advance.center = to_core(cfg.target);
      a.advance.radius_m = real(cfg.switch_radius_m);
      if (cfg.switch_by_progress) a.advance.s_m = real(cfg.target_s_m);
      vf::TaskSegment& b = f.task.segments[1];
      b.kind = tube ? vf::FixtureKind::Cone : vf::FixtureKind::Target;
      b.c_tau = real(cfg.c_tau);
      b.k_d = real(cfg.k_d);
      b.target = to_core(cfg.target);
      b.cone = f.cone;
      b.cone.from_tube = tube;
      b.positioning = f.positioning;
      b.advance.kind = vf::AdvanceKind::Never;
      f.task.count = 2;
      break;
    }
  }
  return f;
}

void fill_path(vf::Path& path, const std::vector<Vec2d>& vertices) {
  if (vertices.empty()) return;
  // Thin the dense world polyline to the core's capacity.
  const std::size_t cap = path.capacity();
  const std::size_t stride = std::max<std::size_t>((vertices.size() + cap - 2) / (cap - 1), 1);
  for (std::size_t i = 0; i < vertices.size(); i += stride)
    path.append(to_core(Vec3d(vertices[i].x(), vertices[i].y(), 0.0)));
  // The last vertex (refused as a duplicate when the stride already took it).
  path.append(to_core(Vec3d(vertices.back().x(), vertices.back().y(), 0.0)));
}

InterimController::InterimController(const ControllerConfig& cfg) : cfg_(cfg) {
  fixture_cfg_ = make_fixture_config(cfg);
  const vf::FixtureConfig& f = fixture_cfg_;
  if (!cfg.path_m.empty()) {
    path_ = std::make_unique<vf::PathBuffer<>>();
    fill_path(*path_, cfg.path_m);
    tracker_ = std::make_unique<vf::ClosestPointTrackerBuffer<>>();
  }
  fixture_ = std::make_unique<vf::VirtualFixture>(f, path_.get(), tracker_.get());
  if (!fixture_->problem().ok())
    throw std::invalid_argument(std::string("vfcore rejects the fixture: ") + fixture_->problem().key + ": " +
                                fixture_->problem().problem);
}

const ControllerState& InterimController::step(const ControllerInput& in, double dt_s) {
  // Sensing: counts to metres (joint space is Cartesian space for the paper's stages).
  Vec3d x;
  for (std::size_t i = 0; i < 3; ++i)
    x(static_cast<Eigen::Index>(i)) = static_cast<double>(in.counts[i]) / cfg_.counts_per_m[i];
  if (!initialised_) {
    x_prev_ = x;
    st_.x_d = x;
    initialised_ = true;
  }
  const Vec3d v_raw = (x - x_prev_) / dt_s;
  x_prev_ = x;
  if (dt_s != filter_dt_s_) {
    filter_dt_s_ = dt_s;
    filter_alpha_ = 1.0 - std::exp(-6.283185307179586 * cfg_.servo.velocity_filter_hz * dt_s);
  }
  const double alpha = filter_alpha_;
  st_.v_est += alpha * (v_raw - st_.v_est);
  st_.x_a = x;

  // Force: codes to a wrench through the calibration matrix, minus the tare.
  Vec6d codes;
  for (int i = 0; i < 6; ++i) codes(i) = in.force_codes[static_cast<std::size_t>(i)];
  if (in.taring) {
    tare_sum_ += codes;
    ++tare_n_;
    tare_codes_ = tare_sum_ / tare_n_;
    st_.f.setZero();
  } else {
    const Vec6d centred = codes - (tare_n_ > 0 ? tare_codes_ : Vec6d::Constant(cfg_.force_zero_code));
    const Vec6d w = cfg_.force_calibration * centred;
    st_.f = cfg_.force_sensor_to_base * w.head<3>();
  }
  st_.faults &= ~kFaultForceSaturated;
  if (in.force_saturated) st_.faults |= kFaultForceSaturated;

  // Vision: the latest measurement, from image pixels to the base frame.
  if (in.new_measurement && in.measurement.path_visible) {
    const double a = cfg_.camera_rotation_deg * 3.14159265358979323846 / 180.0;
    const double ca = std::cos(a), sa = std::sin(a);
    const Vec2d p = in.measurement.point_px;
    const Vec2d t = in.measurement.tangent;
    e_vision_ = cfg_.camera_footprint_m * Vec2d(ca * p.x() - sa * p.y(), sa * p.x() + ca * p.y());
    t_vision_ = Vec2d(ca * t.x() - sa * t.y(), sa * t.x() + ca * t.y()).normalized();
    st_.vision_error_px = p.norm();
    last_vision_s_ = in.t_s;
  }
  st_.have_vision = in.t_s - last_vision_s_ <= cfg_.vision_timeout_s;

  // The fixture step (vfcore, float).
  vf::FixtureOutput out;
  const vf::Vec3 f_core = to_core(st_.f);
  const vf::Vec3 x_core = to_core(x);
  const vf::Admittance& adm = fixture_cfg_.admittance;
  if (cfg_.fixture == FixtureChoice::CurveVision) {
    if (st_.have_vision) {
      vf::ClosestPoint cp;
      cp.point = to_core(x + Vec3d(e_vision_.x(), e_vision_.y(), 0.0));
      cp.tangent = to_core(Vec3d(t_vision_.x(), t_vision_.y(), 0.0));
      cp.valid = true;
      const vf::Guidance g = vf::curve_guidance(cp, x_core, f_core, fixture_cfg_.k_d, adm.c_tau);
      out = vf::apply_admittance(g, adm, fixture_cfg_.scaling, f_core);
      st_.faults &= ~kFaultVisionLost;
    } else {
      st_.faults |= kFaultVisionLost;  // no guidance without a path: hold still
      out = vf::FixtureOutput{};
    }
    st_.error = Vec3d(e_vision_.x(), e_vision_.y(), 0.0);
  } else {
    out = fixture_->step(vf::FixtureInput{x_core, f_core});
    st_.error = from_core(out.error);
  }
  if (in.taring) out = vf::FixtureOutput{};
  st_.v_cmd = from_core(out.v);
  st_.c_tau_eff = static_cast<double>(out.c_tau_eff);
  st_.mode = out.mode;
  st_.target_reached = st_.target_reached || out.reached || out.mode == vf::Mode::Reached;
  st_.fine_engaged = out.mode == vf::Mode::FineFree || out.mode == vf::Mode::FineHard ||
                     out.mode == vf::Mode::SnapVelocity || out.mode == vf::Mode::SnapAcceleration ||
                     out.mode == vf::Mode::Reached;
  st_.task_segment = out.task_segment;

  // Joint servo, eq. (16): PD on the integrated set-point plus velocity
  // feed-forward; the output force becomes a duty, with anti-windup.
  st_.x_d += st_.v_cmd * dt_s;
  bool pwm_saturated = false;
  for (int i = 0; i < 3; ++i) {
    const double f_max = cfg_.peak_force_N[static_cast<std::size_t>(i)];
    const double max_lag = f_max / cfg_.servo.k_p_N_per_m;
    st_.x_d(i) = std::clamp(st_.x_d(i), x(i) - max_lag, x(i) + max_lag);
    const double u = cfg_.servo.k_p_N_per_m * (st_.x_d(i) - x(i)) +
                     cfg_.servo.k_v_N_s_per_m * (st_.v_cmd(i) - st_.v_est(i));
    double duty = u / f_max;
    if (std::fabs(duty) > 1.0) {
      pwm_saturated = true;
      duty = std::clamp(duty, -1.0, 1.0);
    }
    st_.duty[static_cast<std::size_t>(i)] = duty;
  }
  st_.faults &= ~kFaultPwmSaturated;
  if (pwm_saturated) st_.faults |= kFaultPwmSaturated;
  return st_;
}

}  // namespace vfsim::world
