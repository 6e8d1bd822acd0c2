#include "vf/protocol/messages.hpp"

#include "vf/parameters.hpp"
#include "vf/protocol/crc16.hpp"
#include "vf/protocol/wire_io.hpp"

#include <cstring>

namespace vf::protocol {
namespace {

using Writer = WireWriter;
using Reader = WireReader;

// One field list per message, used by Writer (M const) and Reader.
template <class Io, class M>
constexpr void fields_ack(Io& io, M& m) {
  io.u8(m.acked_id);
  io.u16(m.acked_sequence);
}
template <class Io, class M>
constexpr void fields_nack(Io& io, M& m) {
  io.u8(m.acked_id);
  io.u16(m.acked_sequence);
  io.u8(m.reason);
  io.u16(m.detail);
}
template <class Io, class M>
constexpr void fields_command(Io& io, M& m) {
  io.u8(m.command);
}
template <class Io, class M>
void fields_param_set(Io& io, M& m) {
  const std::size_t n = io.count(m.count, kMaxParamsPerMessage);
  // bound: kMaxParamsPerMessage
  for (std::size_t i = 0; i < n; ++i) {
    io.u8(m.entries[i].param);
    io.f32(m.entries[i].value);
  }
}
template <class Io, class H>
void fields_task_header(Io& io, H& h) {
  io.u16(h.task_id);
  io.u8(h.segment_count);
  io.u16(h.vertex_count);
  io.u16(h.blend_samples);
  io.f32(h.c);
  io.f32(h.s1);
  io.f32(h.s2);
  io.f32(h.kappa);
  io.f32(h.v_max);
}
template <class Io, class S>
void fields_segment(Io& io, S& s) {
  io.u8(s.index);
  io.u8(s.kind);
  io.u8(s.advance);
  io.u8(s.flags);
  io.u8(s.scheme);
  io.u8(s.shape_n);
  io.u16(s.smoothing_samples);
  io.f32(s.c_tau);
  io.f32(s.k_d);
  io.f32s(s.target);
  io.f32s(s.geometry);
  io.f32s(s.advance_center);
  io.f32(s.advance_radius_m);
  io.f32(s.advance_s_m);
  io.f32(s.sphere_radius_m);
  io.f32(s.k_c);
  io.f32s(s.k_v);
  io.f32s(s.k_p);
  io.f32(s.reference_speed_mps);
  io.f32(s.slow_radius_m);
  io.f32(s.slow_floor_mps);
  io.f32(s.tolerance_m);
}
template <class Io, class M>
void fields_task_upload(Io& io, M& m) {
  io.u8(m.part);
  switch (static_cast<TaskPart>(m.part)) {
    case TaskPart::Begin:
      fields_task_header(io, m.header);
      return;
    case TaskPart::Segment:
      fields_segment(io, m.segment);
      return;
    case TaskPart::Vertices: {
      io.u16(m.first_vertex);
      const std::size_t n = io.count(m.chunk_count, kMaxVerticesPerChunk);
      // bound: kMaxVerticesPerChunk
      for (std::size_t i = 0; i < n; ++i) io.f32s(m.vertices[i]);
      return;
    }
    case TaskPart::Commit:
      io.u16(m.task_id);
      io.u16(m.vertex_crc);
      return;
  }
  io.fail();  // unknown part
}
template <class Io, class M>
constexpr void fields_tracker_measurement(Io& io, M& m) {
  io.u32(m.sequence);
  io.u64(m.capture_time_us);
  io.u8(m.frame);
  io.u8(m.flags);
  io.f32s(m.point);
  io.f32s(m.tangent);
  io.f32(m.half_width);
}
template <class Io, class M>
constexpr void fields_camera_calibration(Io& io, M& m) {
  io.f32(m.metres_per_pixel);
  io.f32s(m.rotation);
  io.f32s(m.offset_m);
}
template <class Io, class M>
constexpr void fields_telemetry(Io& io, M& m) {
  io.u32(m.tick);
  io.u64(m.time_us);
  io.u8(m.run_state);
  io.u8(m.mode);
  io.u8(m.flags);
  io.u8(m.segment_index);
  io.u32(m.faults);
  io.f32s(m.x_m);
  io.f32s(m.v_mps);
  io.f32s(m.f_n);
  io.f32s(m.v_cmd_mps);
  io.f32s(m.error_m);
  io.f32s(m.x_d_m);
  io.f32s(m.duty);
  io.f32(m.k_f);
  io.f32(m.c_tau_eff);
  io.f32(m.s_hat_m);
  io.u32(m.vision_sequence);
  io.f32(m.vision_age_s);
  io.u32(m.frames_dropped);
  io.u32(m.path_vertices);
}
template <class Io, class M>
constexpr void fields_fault_report(Io& io, M& m) {
  io.u32(m.tick);
  io.u16(m.code);
  io.u8(m.axis);
  io.u8(m.reserved);
  io.f32(m.value);
  io.u32(m.latched);
}
template <class Io, class M>
constexpr void fields_hil_actuation(Io& io, M& m) {
  io.u32(m.tick);
  io.u64(m.time_us);
  io.u8(m.flags);
  io.u8(m.run_state);
  io.u8(m.mode);
  io.u8(m.task_segment);
  io.u32(m.faults);
  io.u32(m.host_tx_bytes);
  io.u32(m.hil_frames_dropped);
  io.f32s(m.x_m);
  io.f32s(m.duty);
}
template <class Io, class M>
constexpr void fields_hil_sensing(Io& io, M& m) {
  io.u32(m.tick);
  io.u64(m.time_us);
  io.u32(m.host_rx_bytes);
  for (auto& c : m.encoder_counts) io.u32(c);
  io.u8(m.encoder_status);
  io.u8(m.force_status);
  io.u8(m.force_channels);
  for (auto& c : m.force_codes) io.i32(c);
}
template <class Io, class M>
void fields_hil_config_image(Io& io, M& m) {
  io.u16(m.offset);
  const std::size_t n = io.count(m.count, kMaxConfigChunk);
  if (n == 0) io.fail();
  io.bytes(m.data, n);
}
template <class Io, class M>
void fields_hil_path(Io& io, M& m) {
  io.u16(m.first_vertex);
  const std::size_t n = io.count(m.count, kMaxVerticesPerChunk);
  if (n == 0) io.fail();
  // bound: kMaxVerticesPerChunk
  for (std::size_t i = 0; i < n; ++i) io.f32s(m.vertices[i]);
}
template <class Io, class M>
constexpr void fields_hil_start(Io& io, M& m) {
  io.u8(m.mode);
  io.u16(m.image_size);
  io.u16(m.image_crc);
  io.u16(m.vertex_count);
  io.u16(m.vertex_crc);
  io.u32(m.timeout_us);
}
template <class Io, class M>
constexpr void fields_hil_ready(Io& io, M& m) {
  io.u8(m.result);
  io.u16(m.detail);
  io.bytes(m.text, kHilReadyTextSize);
}

// Fixed payload sizes (each checked against its field list below, at compile time).
constexpr std::size_t kAckSize = 3;
constexpr std::size_t kNackSize = 6;
constexpr std::size_t kCommandSize = 1;
constexpr std::size_t kParamEntrySize = 5;
constexpr std::size_t kTaskCommitSize = 5;
constexpr std::size_t kTaskVerticesHeader = 4;
constexpr std::size_t kTaskMaxSize = kTaskVerticesHeader + 12 * kMaxVerticesPerChunk;
constexpr std::size_t kTrackerMeasurementSize = 42;
constexpr std::size_t kCameraCalibrationSize = 52;
constexpr std::size_t kFaultReportSize = 16;
constexpr std::size_t kHilActuationSize = 52;
constexpr std::size_t kHilSensingSize = 63;
constexpr std::size_t kHilConfigHeader = 3;
constexpr std::size_t kHilPathHeader = 3;
constexpr std::size_t kHilStartSize = 13;
constexpr std::size_t kHilReadySize = 3 + kHilReadyTextSize;
static_assert(kHilConfigHeader + kMaxConfigChunk <= kMaxPayload, "a full configuration chunk must fit a frame");
static_assert(kTaskMaxSize <= kMaxPayload, "a full vertex chunk must fit a frame");

// The bytes of a field list, at compile time.
template <class M>
constexpr std::size_t wire_size(void (*fields)(WireSize&, M&)) {
  WireSize size;
  M m{};
  fields(size, m);
  return size.size();
}

}  // namespace

std::uint16_t vertex_crc(std::uint16_t crc, const float (*vertices)[3], std::size_t count) {
  // bound: kMaxVerticesPerChunk (a chunk), or Capacity of the host's plan
  for (std::size_t i = 0; i < count; ++i) {
    std::uint8_t bytes[kMaxPayload];
    Writer w(bytes, sizeof bytes);
    w.f32s(vertices[i]);
    crc = crc16_update(crc, bytes, w.size());
  }
  return crc;
}

std::size_t task_part_count(const TaskPlan& plan) {
  const std::size_t chunks = (plan.header.vertex_count + kMaxVerticesPerChunk - 1) / kMaxVerticesPerChunk;
  return 1 + plan.header.segment_count + chunks + 1;
}

TaskUpload task_part(const TaskPlan& plan, std::size_t k) {
  TaskUpload m;
  const std::size_t segments = plan.header.segment_count;
  const std::size_t vertices = plan.header.vertex_count;
  if (k == 0) {
    m.part = static_cast<std::uint8_t>(TaskPart::Begin);
    m.header = plan.header;
  } else if (k <= segments) {
    m.part = static_cast<std::uint8_t>(TaskPart::Segment);
    m.segment = plan.segments[k - 1];
    m.segment.index = static_cast<std::uint8_t>(k - 1);
  } else if (k + 1 < task_part_count(plan)) {
    m.part = static_cast<std::uint8_t>(TaskPart::Vertices);
    const std::size_t first = (k - 1 - segments) * kMaxVerticesPerChunk;
    m.first_vertex = static_cast<std::uint16_t>(first);
    for (std::size_t i = first; i < vertices && m.chunk_count < kMaxVerticesPerChunk; ++i) {
      for (int c = 0; c < 3; ++c) m.vertices[m.chunk_count][c] = plan.vertices[i][c];
      ++m.chunk_count;
    }
  } else {
    m.part = static_cast<std::uint8_t>(TaskPart::Commit);
    m.task_id = plan.header.task_id;
    m.vertex_crc = vertex_crc(kCrcInit, plan.vertices, vertices);
  }
  return m;
}

// A message of variable size: each field checked against the buffer.
#define VF_PROTOCOL_CODEC(M, fields)                                         \
  std::size_t encode_payload(const M& m, std::uint8_t (&out)[kMaxPayload]) { \
    Writer w(out, kMaxPayload);                                              \
    fields(w, m);                                                            \
    return w.ok() ? w.size() : 0;                                            \
  }                                                                          \
  bool decode_payload(const std::uint8_t* data, std::size_t size, M& m) {    \
    m = M{};                                                                 \
    Reader r(data, size);                                                    \
    fields(r, m);                                                            \
    return r.ok() && r.at_end();                                             \
  }
// A message of fixed size: its field list is checked against the size at
// compile time, and the payload's size once, so each field is a plain load
// or store.
#define VF_PROTOCOL_FIXED_CODEC(M, fields, kSize)                                                 \
  static_assert(wire_size<M>(fields<WireSize, M>) == (kSize), #M ": the field list is not " #kSize); \
  static_assert((kSize) <= kMaxPayload, #M ": longer than a payload");                            \
  std::size_t encode_payload(const M& m, std::uint8_t (&out)[kMaxPayload]) {                       \
    FixedWireWriter w(out);                                                                        \
    fields(w, m);                                                                                  \
    return w.size();                                                                               \
  }                                                                                                \
  bool decode_payload(const std::uint8_t* data, std::size_t size, M& m) {                          \
    m = M{};                                                                                       \
    if (size != (kSize)) return false;                                                             \
    FixedWireReader r(data);                                                                       \
    fields(r, m);                                                                                  \
    return true;                                                                                   \
  }
VF_PROTOCOL_FIXED_CODEC(Ack, fields_ack, kAckSize)
VF_PROTOCOL_FIXED_CODEC(Nack, fields_nack, kNackSize)
VF_PROTOCOL_FIXED_CODEC(Command, fields_command, kCommandSize)
VF_PROTOCOL_CODEC(ParamSet, fields_param_set)
VF_PROTOCOL_CODEC(TaskUpload, fields_task_upload)
VF_PROTOCOL_FIXED_CODEC(TrackerMeasurement, fields_tracker_measurement, kTrackerMeasurementSize)
VF_PROTOCOL_FIXED_CODEC(CameraCalibration, fields_camera_calibration, kCameraCalibrationSize)
VF_PROTOCOL_FIXED_CODEC(Telemetry, fields_telemetry, kTelemetryPayloadSize)
VF_PROTOCOL_FIXED_CODEC(FaultReport, fields_fault_report, kFaultReportSize)
VF_PROTOCOL_FIXED_CODEC(HilActuation, fields_hil_actuation, kHilActuationSize)
VF_PROTOCOL_FIXED_CODEC(HilSensing, fields_hil_sensing, kHilSensingSize)
VF_PROTOCOL_CODEC(HilConfigImage, fields_hil_config_image)
VF_PROTOCOL_CODEC(HilPath, fields_hil_path)
VF_PROTOCOL_FIXED_CODEC(HilStart, fields_hil_start, kHilStartSize)
VF_PROTOCOL_FIXED_CODEC(HilReady, fields_hil_ready, kHilReadySize)
#undef VF_PROTOCOL_FIXED_CODEC
#undef VF_PROTOCOL_CODEC

bool is_known_message(std::uint8_t id) { return message_name(id)[0] != '?'; }

bool payload_size_allowed(std::uint8_t id, std::size_t size) {
  switch (static_cast<MessageId>(id)) {
    case MessageId::Ack: return size == kAckSize;
    case MessageId::Nack: return size == kNackSize;
    case MessageId::Command: return size == kCommandSize;
    case MessageId::ParamSet:
      return size >= 1 && size <= 1 + kParamEntrySize * kMaxParamsPerMessage;
    case MessageId::TaskUpload: return size >= kTaskCommitSize && size <= kTaskMaxSize;
    case MessageId::TrackerMeasurement: return size == kTrackerMeasurementSize;
    case MessageId::CameraCalibration: return size == kCameraCalibrationSize;
    case MessageId::Telemetry: return size == kTelemetryPayloadSize;
    case MessageId::FaultReport: return size == kFaultReportSize;
    case MessageId::HilActuation: return size == kHilActuationSize;
    case MessageId::HilSensing: return size == kHilSensingSize;
    case MessageId::HilConfigImage: return size > kHilConfigHeader && size <= kHilConfigHeader + kMaxConfigChunk;
    case MessageId::HilPath:
      return size > kHilPathHeader && size <= kHilPathHeader + 12 * kMaxVerticesPerChunk;
    case MessageId::HilStart: return size == kHilStartSize;
    case MessageId::HilReady: return size == kHilReadySize;
  }
  return false;
}

const char* message_name(std::uint8_t id) {
  switch (static_cast<MessageId>(id)) {
    case MessageId::Ack: return "Ack";
    case MessageId::Nack: return "Nack";
    case MessageId::Command: return "Command";
    case MessageId::ParamSet: return "ParamSet";
    case MessageId::TaskUpload: return "TaskUpload";
    case MessageId::TrackerMeasurement: return "TrackerMeasurement";
    case MessageId::CameraCalibration: return "CameraCalibration";
    case MessageId::Telemetry: return "Telemetry";
    case MessageId::FaultReport: return "FaultReport";
    case MessageId::HilActuation: return "HilActuation";
    case MessageId::HilSensing: return "HilSensing";
    case MessageId::HilConfigImage: return "HilConfigImage";
    case MessageId::HilPath: return "HilPath";
    case MessageId::HilStart: return "HilStart";
    case MessageId::HilReady: return "HilReady";
  }
  return "?";
}

const char* nack_reason_name(std::uint8_t reason) {
  switch (static_cast<NackReason>(reason)) {
    case NackReason::Malformed: return "malformed";
    case NackReason::UnknownParam: return "unknown-param";
    case NackReason::OutOfRange: return "out-of-range";
    case NackReason::Busy: return "busy";
    case NackReason::TaskInvalid: return "task-invalid";
    case NackReason::NoTask: return "no-task";
    case NackReason::Faulted: return "faulted";
    case NackReason::UnknownCommand: return "unknown-command";
    case NackReason::UnsupportedKind: return "unsupported-kind";
    case NackReason::OutOfSequence: return "out-of-sequence";
    case NackReason::NotAccepted: return "not-accepted";
    case NackReason::FieldInvalid: return "field-invalid";
  }
  return "?";
}

const char* param_name(std::uint8_t id) {
  const vf::ParamInfo* p = vf::settable_param(id);
  return p != nullptr ? p->name : "?";
}

// The wire's ids are the table's keys.
constexpr bool same_id(ParamId a, vf::ParamKey b) { return static_cast<unsigned>(a) == static_cast<unsigned>(b); }
static_assert(same_id(ParamId::AdmittanceC, vf::ParamKey::C) &&
                  same_id(ParamId::CTau, vf::ParamKey::CTau) &&
                  same_id(ParamId::KD, vf::ParamKey::KD) &&
                  same_id(ParamId::ScalingS1, vf::ParamKey::S1) &&
                  same_id(ParamId::ScalingS2, vf::ParamKey::S2) &&
                  same_id(ParamId::ScalingKappa, vf::ParamKey::Kappa) &&
                  same_id(ParamId::VMax, vf::ParamKey::VMax) &&
                  same_id(ParamId::ServoKp, vf::ParamKey::ServoKp) &&
                  same_id(ParamId::ServoKv, vf::ParamKey::ServoKv) &&
                  same_id(ParamId::TelemetryDecimation, vf::ParamKey::TelemetryDecimation) &&
                  same_id(ParamId::ForceCutoffHz, vf::ParamKey::ForceCutoffHz) &&
                  same_id(ParamId::VelocityCutoffHz, vf::ParamKey::VelocityCutoffHz) &&
                  same_id(ParamId::VisionTimeoutS, vf::ParamKey::VisionTimeoutS) &&
                  same_id(ParamId::ParamRampS, vf::ParamKey::ParamRampS) &&
                  same_id(ParamId::VisionMode, vf::ParamKey::VisionMode) &&
                  same_id(ParamId::AccumulateSpacingM, vf::ParamKey::AccumulateSpacingM) &&
                  same_id(ParamId::MaxFollowingErrorM, vf::ParamKey::MaxFollowingErrorM),
              "protocol::ParamId and vf::ParamKey number the ParamSet parameters alike");

}  // namespace vf::protocol
