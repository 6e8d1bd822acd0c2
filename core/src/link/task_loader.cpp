#include "vf/link/task_loader.hpp"

namespace vf::runtime {
namespace {


Vec3 vec3(const float (&v)[3]) { return Vec3(v[0], v[1], v[2]); }

bool kind_from_wire(std::uint8_t wire, FixtureKind& kind) {
  switch (static_cast<protocol::WireFixtureKind>(wire)) {
    case protocol::WireFixtureKind::None: kind = FixtureKind::None; return true;
    case protocol::WireFixtureKind::Target: kind = FixtureKind::Target; return true;
    case protocol::WireFixtureKind::Curve: kind = FixtureKind::Curve; return true;
    case protocol::WireFixtureKind::Plane: kind = FixtureKind::Plane; return true;
    case protocol::WireFixtureKind::Tube: kind = FixtureKind::Tube; return true;
    case protocol::WireFixtureKind::Cone: kind = FixtureKind::Cone; return true;
  }
  return false;
}

bool advance_from_wire(std::uint8_t wire, AdvanceKind& kind) {
  switch (static_cast<protocol::WireAdvance>(wire)) {
    case protocol::WireAdvance::Never: kind = AdvanceKind::Never; return true;
    case protocol::WireAdvance::Sphere: kind = AdvanceKind::Sphere; return true;
    case protocol::WireAdvance::ArcLength: kind = AdvanceKind::ArcLength; return true;
    case protocol::WireAdvance::Reached: kind = AdvanceKind::Reached; return true;
    case protocol::WireAdvance::SphereOnPath: kind = AdvanceKind::SphereOnPath; return true;
  }
  return false;
}

bool scheme_from_wire(std::uint8_t wire, FineScheme& scheme) {
  switch (static_cast<protocol::WireFineScheme>(wire)) {
    case protocol::WireFineScheme::Free: scheme = FineScheme::Free; return true;
    case protocol::WireFineScheme::Hard: scheme = FineScheme::Hard; return true;
    case protocol::WireFineScheme::Velocity: scheme = FineScheme::Velocity; return true;
    case protocol::WireFineScheme::Acceleration: scheme = FineScheme::Acceleration; return true;
  }
  return false;
}

// The task-wide part of the configuration, from the Begin header.
FixtureConfig shared_from_header(const protocol::WireTaskHeader& h, Real period_s) {
  FixtureConfig c;
  c.kind = h.segment_count == 1 ? FixtureKind::None : FixtureKind::Task;
  c.admittance.c = h.c;
  c.scaling.s1 = h.s1;
  c.scaling.s2 = h.s2;
  c.scaling.kappa = protocol::limit_from_wire(h.kappa);
  c.scaling.v_max = protocol::limit_from_wire(h.v_max);
  c.task.blend_samples = h.blend_samples;
  c.control_period_s = period_s;
  return c;
}

Reply field_nack(const ConfigProblem& p) {
  return Reply::nack(Refusal::FieldInvalid, field_detail(p.segment, p.field, !p.out_of_range));
}

}  // namespace

bool segment_from_wire(const protocol::WireSegment& w, TaskSegment& out) {
  TaskSegment s;
  if (!kind_from_wire(w.kind, s.kind) || !advance_from_wire(w.advance, s.advance.kind) ||
      !scheme_from_wire(w.scheme, s.positioning.scheme)) {
    return false;
  }
  s.c_tau = w.c_tau;
  s.k_d = w.k_d;
  s.target = vec3(w.target);
  const float* g = w.geometry;
  switch (s.kind) {
    case FixtureKind::Plane:
      s.plane.point = Vec3(g[0], g[1], g[2]);
      s.plane.normal = Vec3(g[3], g[4], g[5]);
      break;
    case FixtureKind::Tube:
      s.tube.radius_m = g[0];
      s.tube.epsilon_m = g[1];
      s.tube.n = w.shape_n;
      break;
    case FixtureKind::Cone:
      s.cone.start = Vec3(g[0], g[1], g[2]);
      s.cone.alpha_deg = g[3];
      s.cone.epsilon_m = g[4];
      s.cone.n = w.shape_n;
      s.cone.from_tube = (w.flags & protocol::kConeFromTube) != 0;
      break;
    default:
      break;
  }
  s.advance.center = vec3(w.advance_center);
  s.advance.radius_m = w.advance_radius_m;
  s.advance.s_m = w.advance_s_m;
  PositioningConfig& p = s.positioning;
  p.sphere_radius_m = w.sphere_radius_m;
  p.k_c = w.k_c;
  p.k_v = vec3(w.k_v);
  p.k_p = vec3(w.k_p);
  p.reference_speed_mps = w.reference_speed_mps;
  p.slow_radius_m = w.slow_radius_m;
  p.slow_floor_mps = w.slow_floor_mps;
  p.slow_inside_sphere = (w.flags & protocol::kNoSlowInsideSphere) == 0;
  p.tolerance_m = w.tolerance_m;
  p.smoothing_samples = w.smoothing_samples;
  out = s;
  return true;
}

Reply TaskLoader::handle(const protocol::TaskUpload& m, Real period_s, FixtureConfig& committed) {
  Reply r = Reply::nack(Refusal::Malformed);
  switch (static_cast<protocol::TaskPart>(m.part)) {
    case protocol::TaskPart::Begin: r = begin(m.header, period_s); break;
    case protocol::TaskPart::Segment: r = segment(m.segment); break;
    case protocol::TaskPart::Vertices: r = vertices(m); break;
    case protocol::TaskPart::Commit:
      r = commit(m, period_s, committed);
      if (!r.ok) committed = FixtureConfig();
      break;
  }
  // Any refused part abandons the upload: the host starts again with Begin.
  if (!r.ok) state_ = State::Idle;
  return r;
}

Reply TaskLoader::begin(const protocol::WireTaskHeader& h, Real period_s) {
  // The path is rewritten in place, so the previous task is gone from here on.
  committed_id_ = 0;
  path_.clear();
  state_ = State::Idle;
  if (h.segment_count < 1 || h.segment_count > vf::kMaxTaskSegments) {
    return Reply::nack(Refusal::OutOfRange, h.segment_count);
  }
  if (h.vertex_count > path_.capacity()) return Reply::nack(Refusal::OutOfRange, h.vertex_count);
  const ConfigProblem shared = check_shared_fields(shared_from_header(h, period_s));
  if (!shared.ok()) return field_nack(shared);
  header_ = h;
  received_mask_ = 0;
  next_vertex_ = 0;
  crc_ = protocol::kCrcInit;
  state_ = State::Loading;
  return Reply::ack();
}

Reply TaskLoader::segment(const protocol::WireSegment& s) {
  if (state_ != State::Loading) return Reply::nack(Refusal::OutOfSequence);
  if (s.index >= header_.segment_count) return Reply::nack(Refusal::OutOfRange, s.index);
  if (!segment_from_wire(s, segments_[s.index])) return Reply::nack(Refusal::UnsupportedKind, s.index);
  const ConfigProblem p = check_segment(segments_[s.index], s.index, shared_from_header(header_, 0).scaling);
  if (!p.ok()) return field_nack(p);
  received_mask_ = static_cast<std::uint8_t>(received_mask_ | (1U << s.index));
  return Reply::ack();
}

Reply TaskLoader::vertices(const protocol::TaskUpload& m) {
  if (state_ != State::Loading) return Reply::nack(Refusal::OutOfSequence);
  if (m.first_vertex != next_vertex_) return Reply::nack(Refusal::OutOfSequence, next_vertex_);
  if (static_cast<std::size_t>(m.first_vertex) + m.chunk_count > header_.vertex_count) {
    return Reply::nack(Refusal::OutOfRange, m.first_vertex);
  }
  // bound: kMaxVerticesPerChunk (the decoder caps chunk_count)
  for (std::size_t i = 0; i < m.chunk_count; ++i) {
    const auto index = static_cast<std::uint16_t>(m.first_vertex + i);
    if (path_.append(vec3(m.vertices[i])) != PathAppend::Ok) {
      return Reply::nack(Refusal::TaskInvalid, index);
    }
  }
  crc_ = protocol::vertex_crc(crc_, m.vertices, m.chunk_count);
  next_vertex_ = static_cast<std::uint16_t>(next_vertex_ + m.chunk_count);
  return Reply::ack();
}

Reply TaskLoader::commit(const protocol::TaskUpload& m, Real period_s, FixtureConfig& c) {
  if (state_ != State::Loading || m.task_id != header_.task_id) {
    return Reply::nack(Refusal::OutOfSequence);
  }
  const std::uint8_t all = static_cast<std::uint8_t>((1U << header_.segment_count) - 1U);
  if (received_mask_ != all) return Reply::nack(Refusal::TaskInvalid, 0xFFFF);
  if (next_vertex_ != header_.vertex_count || m.vertex_crc != crc_) {
    return Reply::nack(Refusal::TaskInvalid, next_vertex_);
  }
  c = shared_from_header(header_, period_s);
  bool needs_path = false;
  if (header_.segment_count == 1) {
    const TaskSegment& s = segments_[0];
    c.kind = s.kind;
    c.admittance.c_tau = s.c_tau;
    c.k_d = s.k_d;
    c.target = s.target;
    c.plane = s.plane;
    c.tube = s.tube;
    c.cone = s.cone;
    c.positioning = s.positioning;
    needs_path = uses_path(s.kind);
  } else {
    c.task.count = header_.segment_count;
    // bound: kMaxTaskSegments (the header is checked on arrival)
    for (std::size_t i = 0; i < header_.segment_count; ++i) {
      c.task.segments[i] = segments_[i];
      needs_path = needs_path || uses_path(segments_[i].kind);
    }
  }
  if (needs_path && path_.segment_count() == 0) return Reply::nack(Refusal::TaskInvalid, 0);
  ConfigProblem problem = check_fixture_config(c);
  // A one-segment task's own keys are those of its segment 0 on the wire.
  if (!problem.ok() && problem.segment < 0 && header_.segment_count == 1 && check_shared_fields(c).ok()) {
    problem.segment = 0;
  }
  if (!problem.ok()) return field_nack(problem);
  committed_id_ = header_.task_id;
  ++commits_;
  state_ = State::Idle;
  return Reply::ack();
}

}  // namespace vf::runtime
