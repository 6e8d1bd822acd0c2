#include "vf/link/config_image.hpp"

#include "vf/protocol/wire_io.hpp"

namespace vf::runtime {
namespace {

using protocol::WireReader;
using protocol::WireWriter;

// Field kinds beyond the wire primitives, one overload per direction.
template <class E>
void enum_field(WireWriter& w, const E& e, E) {
  w.u8(static_cast<std::uint8_t>(e));
}
template <class E>
void enum_field(WireReader& r, E& e, E last) {
  std::uint8_t v = 0;
  r.u8(v);
  if (v > static_cast<std::uint8_t>(last)) r.fail();
  e = static_cast<E>(v);
}
void bool_field(WireWriter& w, const bool& b) { w.u8(b ? 1U : 0U); }
void bool_field(WireReader& r, bool& b) {
  std::uint8_t v = 0;
  r.u8(v);
  if (v > 1U) r.fail();
  b = v == 1U;
}
void int_field(WireWriter& w, const int& v) { w.i32(static_cast<std::int32_t>(v)); }
void int_field(WireReader& r, int& v) {
  std::int32_t x = 0;
  r.i32(x);
  v = static_cast<int>(x);
}
void int_field(WireWriter& w, const std::int8_t& v) { w.u8(static_cast<std::uint8_t>(v)); }
void int_field(WireReader& r, std::int8_t& v) {
  std::uint8_t x = 0;
  r.u8(x);
  v = static_cast<std::int8_t>(x);
}
void int_field(WireWriter& w, const std::int64_t& v) { w.u64(static_cast<std::uint64_t>(v)); }
void int_field(WireReader& r, std::int64_t& v) {
  std::uint64_t x = 0;
  r.u64(x);
  v = static_cast<std::int64_t>(x);
}
// size_t differs between the targets (8 bytes on x86-64, 4 on the M4): one byte on the wire.
void count_field(WireWriter& w, const std::size_t& n, std::size_t max) {
  if (n > max) w.fail();
  w.u8(static_cast<std::uint8_t>(n));
}
void count_field(WireReader& r, std::size_t& n, std::size_t max) {
  std::uint8_t x = 0;
  r.u8(x);
  if (x > max) r.fail();
  n = x;
}
// Fixed-size Eigen matrices: every coefficient in storage (column-major) order.
template <class Io, class M>
void matrix_field(Io& io, M& m) {
  // bound: the fixed-size matrix's coefficients, at most 6 x kMaxForceChannels
  for (Eigen::Index i = 0; i < m.size(); ++i) io.f32(m.data()[i]);
}

template <class Io, class C>
void fields_admittance(Io& io, C& a) {
  io.f32(a.c);
  io.f32(a.c_tau);
}
template <class Io, class C>
void fields_scaling(Io& io, C& s) {
  io.f32(s.s1);
  io.f32(s.s2);
  io.f32(s.kappa);
  io.f32(s.v_max);
}
template <class Io, class C>
void fields_plane(Io& io, C& p) {
  matrix_field(io, p.point);
  matrix_field(io, p.normal);
}
template <class Io, class C>
void fields_tube(Io& io, C& t) {
  io.f32(t.radius_m);
  io.f32(t.epsilon_m);
  int_field(io, t.n);
  bool_field(io, t.hard_wall);
}
template <class Io, class C>
void fields_cone(Io& io, C& c) {
  matrix_field(io, c.start);
  io.f32(c.alpha_deg);
  io.f32(c.epsilon_m);
  int_field(io, c.n);
  bool_field(io, c.hard_wall);
  bool_field(io, c.from_tube);
}
template <class Io, class C>
void fields_positioning(Io& io, C& p) {
  io.f32(p.sphere_radius_m);
  enum_field(io, p.scheme, FineScheme::Acceleration);
  io.f32(p.k_c);
  matrix_field(io, p.k_v);
  matrix_field(io, p.k_p);
  io.f32(p.reference_speed_mps);
  io.f32(p.slow_radius_m);
  io.f32(p.slow_floor_mps);
  bool_field(io, p.slow_inside_sphere);
  io.f32(p.tolerance_m);
  io.u16(p.smoothing_samples);
}
template <class Io, class C>
void fields_advance(Io& io, C& a) {
  enum_field(io, a.kind, AdvanceKind::SphereOnPath);
  matrix_field(io, a.center);
  io.f32(a.radius_m);
  io.f32(a.s_m);
}
template <class Io, class C>
void fields_segment(Io& io, C& s) {
  enum_field(io, s.kind, FixtureKind::Task);
  io.f32(s.c_tau);
  io.f32(s.k_d);
  matrix_field(io, s.target);
  fields_plane(io, s.plane);
  fields_tube(io, s.tube);
  fields_cone(io, s.cone);
  fields_positioning(io, s.positioning);
  fields_advance(io, s.advance);
}
template <class Io, class C>
void fields_fixture(Io& io, C& f) {
  enum_field(io, f.kind, FixtureKind::Task);
  fields_admittance(io, f.admittance);
  fields_scaling(io, f.scaling);
  matrix_field(io, f.target);
  io.f32(f.k_d);
  fields_plane(io, f.plane);
  fields_tube(io, f.tube);
  fields_cone(io, f.cone);
  fields_positioning(io, f.positioning);
  for (auto& s : f.task.segments) fields_segment(io, s);
  count_field(io, f.task.count, kMaxTaskSegments);
  io.u16(f.task.blend_samples);
  io.f32(f.control_period_s);
  io.f32(f.curvature_speed.lateral_accel_mps2);
  io.f32(f.curvature_speed.lookahead_m);
}
template <class Io, class C>
void fields_sensing(Io& io, C& s) {
  for (auto& a : s.axis) {
    io.f32(a.counts_per_m);
    int_field(io, a.sign);
    int_field(io, a.offset_counts);
  }
  io.u8(s.force_channels);
  matrix_field(io, s.calibration);
  matrix_field(io, s.sensor_to_base);
  io.f32(s.force_cutoff_hz);
  io.f32(s.velocity_cutoff_hz);
  io.u16(s.tare_samples);
}
template <class Io, class C>
void fields_servo(Io& io, C& s) {
  matrix_field(io, s.gains.k_p);
  matrix_field(io, s.gains.k_v);
  matrix_field(io, s.newtons_per_duty);
  io.f32(s.duty_limit);
  io.f32(s.max_following_error_m);
}
template <class Io, class C>
void fields_prediction(Io& io, C& p) {
  bool_field(io, p.latency_compensation);
  bool_field(io, p.curvature_feed_forward);
  io.f32(p.max_shift_m);
  io.f32(p.lead_time_s);
  io.f32(p.curvature_min_baseline_m);
  io.f32(p.curvature_smoothing);
  io.f32(p.max_curvature_per_m);
  bool_field(io, p.point_uses_position_at_receipt);
}
template <class Io, class C>
void fields_safety(Io& io, C& s) {
  io.i32(s.force_code_min);
  io.i32(s.force_code_max);
  io.i32(s.force_rail_margin_codes);
  io.f32(s.force_stuck_s);
  io.f32(s.max_joint_speed_mps);
  io.f32(s.encoder_jump_margin_m);
  io.f32(s.following_error_limit_m);
  io.f32(s.following_error_time_s);
  io.f32(s.overrun_factor);
  matrix_field(io, s.workspace_min_m);
  matrix_field(io, s.workspace_max_m);
  io.f32(s.max_velocity_mps);
  io.f32(s.max_acceleration_mps2);
  io.u8(s.vision_stale_frames);
  enum_field(io, s.vision_safe_mode, safety::VisionSafeMode::IsotropicSlow);
  io.f32(s.slow_speed_mps);
  io.f32(s.bucket_limit);
  io.f32(s.bucket_leak_per_s);
  io.f32(s.host_silence_s);
}
// The one field list of ControllerConfig. A field added to the config (or to
// any struct in it) must be added here: test_config_image fails on the
// struct's size until it is.
template <class Io, class C>
void fields_config(Io& io, C& c) {
  io.f32(c.rate_hz);
  fields_sensing(io, c.sensing);
  fields_servo(io, c.servo);
  fields_fixture(io, c.fixture);
  enum_field(io, c.vision_mode, VisionMode::Accumulate);
  io.f32(c.vision_timeout_s);
  fields_prediction(io, c.vision_prediction);
  io.f32(c.accumulate_spacing_m);
  io.f32(c.param_ramp_s);
  io.u16(c.telemetry_decimation);
  fields_safety(io, c.safety);
  io.u16(c.fixture_rate_divisor);
  io.f32(c.progress.stall_time_s);
  io.f32(c.progress.min_progress_m);
}

}  // namespace

std::size_t encode_config(const ControllerConfig& config, std::uint8_t* out, std::size_t capacity) {
  WireWriter w(out, capacity);
  w.u8(kConfigImageVersion);
  fields_config(w, config);
  return w.ok() ? w.size() : 0;
}

bool decode_config(const std::uint8_t* data, std::size_t size, ControllerConfig& config) {
  WireReader r(data, size);
  std::uint8_t version = 0;
  r.u8(version);
  if (version != kConfigImageVersion) return false;
  ControllerConfig c;
  fields_config(r, c);
  if (!r.ok() || !r.at_end()) return false;
  config = c;
  return true;
}

}  // namespace vf::runtime
