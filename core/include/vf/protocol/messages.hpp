#pragma once
// The messages of the vfcore link (docs/protocol.md has the byte layout of
// each). Plain structs of fixed size; integers little-endian on the wire and
// float as IEEE-754 binary32 little-endian. Each struct names its id; one
// field list per message (messages.cpp) drives both encoding and decoding, so
// the two cannot disagree.
#include "vf/protocol/crc16.hpp"
#include "vf/protocol/frame.hpp"

#include <limits>

namespace vf::protocol {

enum class MessageId : std::uint8_t {
  Ack = 0x01,
  Nack = 0x02,
  Command = 0x10,
  ParamSet = 0x11,
  TaskUpload = 0x12,
  TrackerMeasurement = 0x13,
  CameraCalibration = 0x14,
  Telemetry = 0x20,
  FaultReport = 0x21,
  // The HIL link (docs/hil.md): a second serial port between the firmware
  // and a simulated world.
  HilActuation = 0x30,    // firmware -> world: PWM duties and the tick's outcome
  HilSensing = 0x31,      // world -> firmware: encoder counts and force ADC codes
  HilConfigImage = 0x32,  // world -> firmware: part of the controller configuration image
  HilPath = 0x33,         // world -> firmware: path vertices
  HilStart = 0x34,        // world -> firmware: check what was sent, configure, start
  HilReady = 0x35,        // firmware -> world: the answer to HilStart
};

const char* message_name(std::uint8_t id);
bool is_known_message(std::uint8_t id);
// The payload sizes the frame layer accepts for an id (variable-length
// messages: header plus 0..max entries; the payload decoder checks the count).
bool payload_size_allowed(std::uint8_t id, std::size_t size);

enum class NackReason : std::uint8_t {
  Malformed = 1,        // payload inconsistent (count vs size, bad enum value)
  UnknownParam = 2,     // detail: index of the entry in the ParamSet
  OutOfRange = 3,       // detail: index of the entry (ParamSet) or segment/vertex
  Busy = 4,             // not allowed in the current run state
  TaskInvalid = 5,      // detail: segment index, or vertex index
  NoTask = 6,           // start without a committed task
  Faulted = 7,          // a fault is latched; send ClearFault first
  UnknownCommand = 8,
  UnsupportedKind = 9,  // detail: segment index
  OutOfSequence = 10,   // a task part that does not follow the previous one
  NotAccepted = 11,     // a valid message this node does not take (e.g. Telemetry)
  FieldInvalid = 12,    // TaskUpload: detail = vf::field_detail(segment, vf::ParamKey)
};
const char* nack_reason_name(std::uint8_t reason);

struct Ack {
  static constexpr MessageId kId = MessageId::Ack;
  std::uint8_t acked_id = 0;
  std::uint16_t acked_sequence = 0;
};

struct Nack {
  static constexpr MessageId kId = MessageId::Nack;
  std::uint8_t acked_id = 0;
  std::uint16_t acked_sequence = 0;
  std::uint8_t reason = 0;   // NackReason
  std::uint16_t detail = 0;  // which entry, segment or vertex (see NackReason)
};

enum class CommandCode : std::uint8_t { Start = 1, Stop = 2, Tare = 3, ClearFault = 4 };

struct Command {
  static constexpr MessageId kId = MessageId::Command;
  std::uint8_t command = 0;  // CommandCode
};

// Runtime parameters. Values are float on the wire; integer parameters
// (decimation, mode) carry an integral float. The numbers are those of
// vf::ParamKey, whose table (vf/parameters.hpp) holds the name, unit, range
// and live rule of each.
enum class ParamId : std::uint8_t {
  AdmittanceC = 1,         // c, (m/s)/N
  CTau = 2,                // c_tau, [0, 1]
  KD = 3,                  // k_d, 1/m
  ScalingS1 = 4,           // s1 of eq. (31)
  ScalingS2 = 5,           // s2, s/m
  ScalingKappa = 6,        // kappa, m/s
  VMax = 7,                // v_max, m/s
  ServoKp = 8,             // k_p of eq. (16), N/m, all axes
  ServoKv = 9,             // k_v of eq. (16), N s/m, all axes
  TelemetryDecimation = 10,  // send every Nth tick, 1..1000
  ForceCutoffHz = 11,      // force low-pass corner
  VelocityCutoffHz = 12,   // velocity estimate low-pass corner
  VisionTimeoutS = 13,     // a measurement older than this is stale
  ParamRampS = 14,         // bumpless ramp time of c, c_tau, k_d and scaling
  VisionMode = 15,         // 0 off, 1 paper, 2 accumulate
  AccumulateSpacingM = 16,  // minimum vertex spacing in accumulate mode
  MaxFollowingErrorM = 17,  // clamp of |x_d - x| (anti-windup)
};
// The table's name of a ParamSet id, or "?".
const char* param_name(std::uint8_t id);

constexpr std::size_t kMaxParamsPerMessage = 16;

struct ParamEntry {
  std::uint8_t param = 0;  // ParamId
  float value = 0;
};

struct ParamSet {
  static constexpr MessageId kId = MessageId::ParamSet;
  std::uint8_t count = 0;
  ParamEntry entries[kMaxParamsPerMessage];
};

// Fixture kinds on the wire. The numbers are the protocol's, independent of
// the order of vf::FixtureKind; the runtime maps them and Nacks a kind it
// does not implement (UnsupportedKind).
enum class WireFixtureKind : std::uint8_t {
  None = 0,
  Target = 1,
  Curve = 2,
  Plane = 3,
  Tube = 4,
  Cone = 5,
};

// vf::AdvanceKind and vf::FineScheme on the wire.
enum class WireAdvance : std::uint8_t { Never = 0, Sphere = 1, ArcLength = 2, Reached = 3, SphereOnPath = 4 };
enum class WireFineScheme : std::uint8_t { Free = 0, Hard = 1, Velocity = 2, Acceleration = 3 };
// kNoSlowInsideSphere is PositioningConfig::slow_inside_sphere = false: a
// set bit turns the reduction off, so a segment with flags 0 keeps the
// default (reduction on inside S for free and hard).
enum WireSegmentFlags : std::uint8_t { kConeFromTube = 1U << 0, kNoSlowInsideSphere = 1U << 1 };

constexpr std::size_t kMaxTaskSegments = 8;
constexpr std::size_t kGeometryParams = 6;
constexpr std::size_t kMaxVerticesPerChunk = 16;

enum class TaskPart : std::uint8_t { Begin = 1, Segment = 2, Vertices = 3, Commit = 4 };

// Wire convention for kappa and v_max (TaskUpload, ParamSet): a negative
// value stands for infinity (no knee, no clamp).
inline float limit_from_wire(float v) { return v < 0 ? std::numeric_limits<float>::infinity() : v; }

// The task-wide part of vf::FixtureConfig (TaskPart::Begin).
struct WireTaskHeader {
  std::uint16_t task_id = 0;
  std::uint8_t segment_count = 0;   // 1: the segment is the fixture; 2..8: a vf task
  std::uint16_t vertex_count = 0;   // path vertices to follow (shared by all segments)
  std::uint16_t blend_samples = 10; // direction blend at a switch (tasks)
  float c = 0;       // (m/s)/N
  float s1 = 1;
  float s2 = 0;      // s/m
  float kappa = -1;  // m/s; negative: infinity (no knee)
  float v_max = -1;  // m/s; negative: infinity (no clamp)
};

// One segment: the fields of vf::TaskSegment (TaskPart::Segment).
//   geometry[6]: Plane: point (3), normal (3); Tube: radius_m, epsilon_m;
//                Cone: start (3), alpha_deg, epsilon_m; otherwise unused (0).
struct WireSegment {
  std::uint8_t index = 0;
  std::uint8_t kind = 0;           // WireFixtureKind
  std::uint8_t advance = 0;        // WireAdvance
  std::uint8_t flags = 0;          // WireSegmentFlags
  std::uint8_t scheme = 1;         // WireFineScheme (Target, Cone)
  std::uint8_t shape_n = 1;        // n of eqs. (19), (28) (Tube, Cone)
  std::uint16_t smoothing_samples = 5;
  float c_tau = 1;
  float k_d = 0;                   // 1/m
  float target[3] = {0, 0, 0};     // x_t, m
  float geometry[kGeometryParams] = {0, 0, 0, 0, 0, 0};
  float advance_center[3] = {0, 0, 0};
  float advance_radius_m = 0;
  float advance_s_m = 0;
  float sphere_radius_m = 0;       // positioning: rho
  float k_c = 5;
  float k_v[3] = {20, 40, 40};
  float k_p[3] = {25, 400, 400};
  float reference_speed_mps = 0;
  float slow_radius_m = 0;
  float slow_floor_mps = 0.0001F;
  float tolerance_m = 0;
};

struct TaskUpload {
  static constexpr MessageId kId = MessageId::TaskUpload;
  std::uint8_t part = 0;  // TaskPart
  WireTaskHeader header;  // Begin
  WireSegment segment;    // Segment
  // Vertices: path vertices [first_vertex, first_vertex + chunk_count)
  std::uint16_t first_vertex = 0;
  std::uint8_t chunk_count = 0;
  float vertices[kMaxVerticesPerChunk][3] = {};
  // Commit
  std::uint16_t task_id = 0;
  std::uint16_t vertex_crc = 0;  // vertex_crc() of every vertex, in order
};

// CRC-16/MCRF4XX continued over vertices as they are sent (x, y, z as
// binary32 little-endian, 12 bytes each). Start from kCrcInit.
std::uint16_t vertex_crc(std::uint16_t crc, const float (*vertices)[3], std::size_t count);

// A whole task as its sequence of TaskUpload parts: Begin, one Segment per
// segment, the vertices in chunks of kMaxVerticesPerChunk, Commit (with the
// vertex CRC). header.segment_count and header.vertex_count give the sizes
// of `segments` and `vertices`. Both the host tools and the tests upload
// through this, so there is one way to cut a task into frames.
struct TaskPlan {
  WireTaskHeader header;
  const WireSegment* segments = nullptr;
  const float (*vertices)[3] = nullptr;
};
std::size_t task_part_count(const TaskPlan& plan);
// Part k, 0 <= k < task_part_count(plan).
TaskUpload task_part(const TaskPlan& plan, std::size_t k);

enum class MeasurementFrame : std::uint8_t { Base = 0, Pixels = 1 };
enum MeasurementFlags : std::uint8_t { kHasHalfWidth = 1U << 0 };

struct TrackerMeasurement {
  static constexpr MessageId kId = MessageId::TrackerMeasurement;
  std::uint32_t sequence = 0;          // the tracker's frame counter
  std::uint64_t capture_time_us = 0;   // the tracker's clock
  std::uint8_t frame = 0;              // MeasurementFrame
  std::uint8_t flags = 0;              // MeasurementFlags
  float point[3] = {0, 0, 0};    // closest path point: m (Base) or px (Pixels, z unused)
  float tangent[3] = {0, 0, 0};  // unit tangent there (Pixels: image plane, z unused)
  float half_width = 0;          // tube half-width, m or px, if kHasHalfWidth
};

// Pixels -> base frame: p_base = R (metres_per_pixel (u, v, 0)) + offset.
struct CameraCalibration {
  static constexpr MessageId kId = MessageId::CameraCalibration;
  float metres_per_pixel = 0;
  float rotation[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, camera -> base
  float offset_m[3] = {0, 0, 0};
};

enum TelemetryFlags : std::uint8_t {
  kTelemetryClamped = 1U << 0,       // v_max clamp hit
  kTelemetryVisionStale = 1U << 1,
  kTelemetryDutySaturated = 1U << 2,  // some axis at its duty limit
  kTelemetryMotorsEnabled = 1U << 3,
  kTelemetryBrake = 1U << 4,
  kTelemetryStalled = 1U << 5,        // no task progress for stall_time_s (vf/progress_monitor.hpp)
};

// The decimated state record of the runtime.
struct Telemetry {
  static constexpr MessageId kId = MessageId::Telemetry;
  std::uint32_t tick = 0;
  std::uint64_t time_us = 0;
  std::uint8_t run_state = 0;   // vf::runtime::RunState
  std::uint8_t mode = 0;        // vf::Mode of the fixture
  std::uint8_t flags = 0;       // TelemetryFlags
  std::uint8_t segment_index = 0;
  std::uint32_t faults = 0;     // latched fault bits
  float x_m[3] = {0, 0, 0};     // sensed position
  float v_mps[3] = {0, 0, 0};   // estimated velocity
  float f_n[3] = {0, 0, 0};     // force, base frame, filtered
  float v_cmd_mps[3] = {0, 0, 0};  // fixture output after scaling
  float error_m[3] = {0, 0, 0};    // e
  float x_d_m[3] = {0, 0, 0};      // servo set-point
  float duty[3] = {0, 0, 0};
  float k_f = 0;
  float c_tau_eff = 0;
  float s_hat_m = 0;
  std::uint32_t vision_sequence = 0;
  float vision_age_s = 0;
  std::uint32_t frames_dropped = 0;  // the runtime's decoder, all error counters
  std::uint32_t path_vertices = 0;
};

// Its payload's size (fixed): 132 bytes, a 138-byte frame.
constexpr std::size_t kTelemetryPayloadSize = 132;
// The frame's bytes on the wire, delimiter included.
constexpr std::size_t kTelemetryWireSize = kHeaderSize + kTelemetryPayloadSize + kCrcSize + 2;

struct FaultReport {
  static constexpr MessageId kId = MessageId::FaultReport;
  std::uint32_t tick = 0;
  std::uint16_t code = 0;   // vf::runtime::Fault bit index
  std::uint8_t axis = 0;    // 0xFF when not axis-specific
  std::uint8_t reserved = 0;
  float value = 0;          // the offending value (or 0)
  std::uint32_t latched = 0;  // all latched fault bits
};

enum HilActuationFlags : std::uint8_t {
  kHilEnabled = 1U << 0,
  kHilBrake = 1U << 1,
  kHilReached = 1U << 2,         // the fixture reports the target reached this tick
  kHilSensingTimeout = 1U << 3,  // no valid HilSensing in time: the tick ran on a timeout status
};

// Sent after every tick: what the world's motors get, and what the world
// cannot see from its own state (the fixture's mode and segment, faults).
struct HilActuation {
  static constexpr MessageId kId = MessageId::HilActuation;
  std::uint32_t tick = 0;          // the HilSensing tick this answers
  std::uint64_t time_us = 0;       // the tick's clock (lock-step: the world's, echoed)
  std::uint8_t flags = 0;          // HilActuationFlags
  std::uint8_t run_state = 0;      // vf::runtime::RunState
  std::uint8_t mode = 0;           // vf::Mode of the fixture
  std::uint8_t task_segment = 0;
  std::uint32_t faults = 0;        // latched fault bits
  std::uint32_t host_tx_bytes = 0; // every byte written to the host link so far (lock-step)
  std::uint32_t hil_frames_dropped = 0;  // bad frames on the HIL link, all error counters
  float x_m[3] = {0, 0, 0};        // sensed position (the world's tracker places measurements with it)
  float duty[3] = {0, 0, 0};
};

struct HilSensing {
  static constexpr MessageId kId = MessageId::HilSensing;
  std::uint32_t tick = 0;          // counts from 0 in a session
  std::uint64_t time_us = 0;       // the world's clock (lock-step: the firmware's clock)
  std::uint32_t host_rx_bytes = 0; // every byte the world wrote to the host link so far (lock-step)
  std::uint32_t encoder_counts[3] = {0, 0, 0};
  std::uint8_t encoder_status = 0;  // vf::hal::EncoderStatus bits
  std::uint8_t force_status = 0;    // vf::hal::ForceAdcStatus bits
  std::uint8_t force_channels = 0;
  std::int32_t force_codes[8] = {0, 0, 0, 0, 0, 0, 0, 0};
};

// The controller's configuration (vf::runtime::encode_config) in chunks.
constexpr std::size_t kMaxConfigChunk = 224;
struct HilConfigImage {
  static constexpr MessageId kId = MessageId::HilConfigImage;
  std::uint16_t offset = 0;  // byte offset into the image
  std::uint8_t count = 0;    // bytes in this chunk, 1..kMaxConfigChunk
  std::uint8_t data[kMaxConfigChunk] = {};
};

// Path vertices (the path buffer's contents), in order.
struct HilPath {
  static constexpr MessageId kId = MessageId::HilPath;
  std::uint16_t first_vertex = 0;
  std::uint8_t count = 0;  // 1..kMaxVerticesPerChunk
  float vertices[kMaxVerticesPerChunk][3] = {};
};

enum class HilMode : std::uint8_t {
  LockStep = 0,     // one tick per HilSensing; the firmware's clock is the world's
  FreeRunning = 1,  // the firmware's own timer ticks; late sensing is a timeout
};

struct HilStart {
  static constexpr MessageId kId = MessageId::HilStart;
  std::uint8_t mode = 0;            // HilMode
  std::uint16_t image_size = 0;     // bytes of the configuration image
  std::uint16_t image_crc = 0;      // CRC-16/MCRF4XX of the image
  std::uint16_t vertex_count = 0;
  std::uint16_t vertex_crc = 0;     // vertex_crc() of every vertex, in order
  std::uint32_t timeout_us = 0;     // how long the firmware waits for a HilSensing
};

enum class HilResult : std::uint8_t {
  Ready = 0,
  BadImage = 1,    // size or CRC differs from what arrived, or the image does not decode
  BadPath = 2,     // vertex count or CRC differs, or a vertex was refused (detail: index)
  Rejected = 3,    // the runtime rejects the configuration (field and problem say why)
  BadMode = 4,
};
constexpr std::size_t kHilReadyTextSize = 96;

struct HilReady {
  static constexpr MessageId kId = MessageId::HilReady;
  std::uint8_t result = 0;   // HilResult
  std::uint16_t detail = 0;  // vertex index or field index
  // NUL-padded ASCII: "field: problem" when Rejected.
  std::uint8_t text[kHilReadyTextSize] = {};
};

// Payload encoding: returns the payload size (0 on an invalid count, which
// only a caller bug produces). Decoding: false when the payload is
// inconsistent (size vs count, a count beyond its maximum).
#define VF_PROTOCOL_MESSAGE(M)                                               \
  std::size_t encode_payload(const M& m, std::uint8_t (&out)[kMaxPayload]); \
  bool decode_payload(const std::uint8_t* data, std::size_t size, M& m);
VF_PROTOCOL_MESSAGE(Ack)
VF_PROTOCOL_MESSAGE(Nack)
VF_PROTOCOL_MESSAGE(Command)
VF_PROTOCOL_MESSAGE(ParamSet)
VF_PROTOCOL_MESSAGE(TaskUpload)
VF_PROTOCOL_MESSAGE(TrackerMeasurement)
VF_PROTOCOL_MESSAGE(CameraCalibration)
VF_PROTOCOL_MESSAGE(Telemetry)
VF_PROTOCOL_MESSAGE(FaultReport)
VF_PROTOCOL_MESSAGE(HilActuation)
VF_PROTOCOL_MESSAGE(HilSensing)
VF_PROTOCOL_MESSAGE(HilConfigImage)
VF_PROTOCOL_MESSAGE(HilPath)
VF_PROTOCOL_MESSAGE(HilStart)
VF_PROTOCOL_MESSAGE(HilReady)
#undef VF_PROTOCOL_MESSAGE

// Decodes a frame's payload as M; false when the id differs or the payload
// is inconsistent.
template <class M>
bool decode_message(const FrameView& frame, M& m) {
  return frame.id == static_cast<std::uint8_t>(M::kId) &&
         decode_payload(frame.payload, frame.payload_size, m);
}

// Numbers a sender's frames and builds them.
class MessageEncoder {
 public:
  // Encodes m as the next frame into out; returns the wire size (0 when the
  // capacity is too small, and then the sequence number is not used up).
  template <class M>
  std::size_t encode(const M& m, std::uint8_t* out, std::size_t capacity) {
    std::uint8_t payload[kMaxPayload];
    const std::size_t n = encode_payload(m, payload);
    if (n == 0) return 0;
    const std::size_t size =
        encode_frame(static_cast<std::uint8_t>(M::kId), next_sequence_, payload, n, out, capacity);
    if (size != 0) ++next_sequence_;
    return size;
  }
  // Uses up the next sequence number, for a frame built later (that of a
  // FrameStreamEncoder).
  std::uint16_t take_sequence() { return next_sequence_++; }
  std::uint16_t next_sequence() const { return next_sequence_; }
  void set_next_sequence(std::uint16_t s) { next_sequence_ = s; }

 private:
  std::uint16_t next_sequence_ = 0;
};

}  // namespace vf::protocol
