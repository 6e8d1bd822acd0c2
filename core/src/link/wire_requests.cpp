#include "vf/link/wire_requests.hpp"

#include <limits>

namespace vf::runtime {
namespace {

using protocol::NackReason;

constexpr bool same(Refusal r, NackReason n) { return static_cast<std::uint8_t>(r) == static_cast<std::uint8_t>(n); }
static_assert(same(Refusal::Malformed, NackReason::Malformed) && same(Refusal::UnknownParam, NackReason::UnknownParam) &&
                  same(Refusal::OutOfRange, NackReason::OutOfRange) && same(Refusal::Busy, NackReason::Busy) &&
                  same(Refusal::TaskInvalid, NackReason::TaskInvalid) && same(Refusal::NoTask, NackReason::NoTask) &&
                  same(Refusal::Faulted, NackReason::Faulted) &&
                  same(Refusal::UnknownCommand, NackReason::UnknownCommand) &&
                  same(Refusal::UnsupportedKind, NackReason::UnsupportedKind) &&
                  same(Refusal::OutOfSequence, NackReason::OutOfSequence) &&
                  same(Refusal::NotAccepted, NackReason::NotAccepted) &&
                  same(Refusal::FieldInvalid, NackReason::FieldInvalid),
              "a refusal goes out as the Nack reason of the same number");
static_assert(kMaxParamChanges == protocol::kMaxParamsPerMessage, "a ParamSet fits one ParamRequest");

}  // namespace

NackReason nack_reason(Refusal r) { return static_cast<NackReason>(static_cast<std::uint8_t>(r)); }

bool command_from_wire(std::uint8_t code, RunCommand& out) {
  switch (static_cast<protocol::CommandCode>(code)) {
    case protocol::CommandCode::Start: out = RunCommand::Start; return true;
    case protocol::CommandCode::Stop: out = RunCommand::Stop; return true;
    case protocol::CommandCode::Tare: out = RunCommand::Tare; return true;
    case protocol::CommandCode::ClearFault: out = RunCommand::ClearFault; return true;
  }
  return false;
}

ParamRequest params_from_wire(const protocol::ParamSet& m, safety::FaultLatch& faults) {
  ParamRequest r;
  const std::size_t n = m.count < protocol::kMaxParamsPerMessage ? m.count : protocol::kMaxParamsPerMessage;
  r.count = static_cast<std::uint8_t>(n);
  // The first value not computable latches; the later ones are still refused.
  bool latched = false;
  // bound: kMaxParamsPerMessage
  for (std::size_t i = 0; i < n; ++i) {
    const protocol::ParamEntry& e = m.entries[i];
    ParamChange& c = r.changes[i];
    c.key = static_cast<ParamKey>(e.param);
    if (!safety::is_computable(e.value)) {
      if (!latched) {
        faults.detect(safety::Fault::NonFinite, static_cast<std::uint8_t>(safety::kWhereRequest | (i & 0x0FU)),
                      e.value);
      }
      latched = true;
      c.value = std::numeric_limits<Real>::quiet_NaN();
      continue;
    }
    const ParamInfo* p = settable_param(e.param);
    c.value = p != nullptr && p->type == ParamType::RealOrInfinity ? protocol::limit_from_wire(e.value) : e.value;
  }
  return r;
}

VisionSample sample_from_wire(const protocol::TrackerMeasurement& m) {
  VisionSample s;
  s.sequence = m.sequence;
  s.capture_time_us = m.capture_time_us;
  switch (static_cast<protocol::MeasurementFrame>(m.frame)) {
    case protocol::MeasurementFrame::Base: s.frame = SampleFrame::Base; break;
    case protocol::MeasurementFrame::Pixels: s.frame = SampleFrame::Pixels; break;
    default: s.frame = SampleFrame::Unknown; break;
  }
  s.point = Vec3(m.point[0], m.point[1], m.point[2]);
  s.tangent = Vec3(m.tangent[0], m.tangent[1], m.tangent[2]);
  s.has_half_width = (m.flags & protocol::kHasHalfWidth) != 0;
  s.half_width = m.half_width;
  return s;
}

bool camera_from_wire(const protocol::CameraCalibration& m, safety::FaultLatch& faults, CameraCalibration& out) {
  safety::RequestCheck check;
  const float scale[1] = {m.metres_per_pixel};
  check.add(scale);
  check.add(m.rotation);
  check.add(m.offset_m);
  if (!check.finish(faults)) return false;
  out.metres_per_pixel = m.metres_per_pixel;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) out.rotation(row, col) = m.rotation[row * 3 + col];
  }
  out.offset_m = Vec3(m.offset_m[0], m.offset_m[1], m.offset_m[2]);
  return true;
}

bool check_task_values(const protocol::TaskUpload& m, safety::FaultLatch& faults, ParamKey* bad_key) {
  safety::RequestCheck check;
  // keys[i] names the i-th value checked, in the order checked.
  ParamKey keys[40] = {};
  std::size_t key_count = 0;
  auto name = [&keys, &key_count](ParamKey k, std::size_t n) {
    for (std::size_t i = 0; i < n && key_count < sizeof keys / sizeof keys[0]; ++i) keys[key_count++] = k;
  };
  switch (static_cast<protocol::TaskPart>(m.part)) {
    case protocol::TaskPart::Begin: {
      const float h[5] = {m.header.c, m.header.s1, m.header.s2, m.header.kappa, m.header.v_max};
      check.add(h);
      const ParamKey hk[5] = {ParamKey::C, ParamKey::S1, ParamKey::S2, ParamKey::Kappa, ParamKey::VMax};
      for (const ParamKey k : hk) name(k, 1);
      break;
    }
    case protocol::TaskPart::Segment: {
      const protocol::WireSegment& s = m.segment;
      const float scalars[10] = {s.c_tau,           s.k_d,          s.advance_radius_m,    s.advance_s_m,
                                 s.sphere_radius_m, s.k_c,          s.reference_speed_mps, s.slow_radius_m,
                                 s.slow_floor_mps,  s.tolerance_m};
      const ParamKey sk[10] = {ParamKey::CTau,          ParamKey::KD,         ParamKey::SwitchRadius,
                               ParamKey::SwitchS,       ParamKey::SphereRadius, ParamKey::KC,
                               ParamKey::ReferenceSpeed, ParamKey::SlowRadius, ParamKey::SlowFloor,
                               ParamKey::Tolerance};
      for (const ParamKey k : sk) name(k, 1);
      check.add(scalars);
      check.add(s.target);
      name(ParamKey::Target, 3);
      check.add(s.geometry);
      switch (static_cast<protocol::WireFixtureKind>(s.kind)) {
        case protocol::WireFixtureKind::Plane:
          name(ParamKey::PlanePoint, 3);
          name(ParamKey::PlaneNormal, 3);
          break;
        case protocol::WireFixtureKind::Tube:
          name(ParamKey::TubeRadius, 1);
          name(ParamKey::Epsilon, 1);
          name(ParamKey::Geometry, 4);
          break;
        case protocol::WireFixtureKind::Cone:
          name(ParamKey::ConeStart, 3);
          name(ParamKey::ConeAlphaDeg, 1);
          name(ParamKey::Epsilon, 1);
          name(ParamKey::Geometry, 1);
          break;
        default:
          name(ParamKey::Geometry, 6);
          break;
      }
      check.add(s.advance_center);
      name(ParamKey::SwitchCenter, 3);
      check.add(s.k_v);
      name(ParamKey::KV, 3);
      check.add(s.k_p);
      name(ParamKey::KP, 3);
      break;
    }
    case protocol::TaskPart::Vertices: {
      const std::size_t n =
          m.chunk_count < protocol::kMaxVerticesPerChunk ? m.chunk_count : protocol::kMaxVerticesPerChunk;
      // bound: kMaxVerticesPerChunk
      for (std::size_t i = 0; i < n; ++i) check.add(m.vertices[i]);
      break;
    }
    case protocol::TaskPart::Commit:
      break;
  }
  const bool ok = check.finish(faults);
  if (!ok && bad_key != nullptr && check.bad_index() < key_count) *bad_key = keys[check.bad_index()];
  return ok;
}

}  // namespace vf::runtime
