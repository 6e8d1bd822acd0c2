// Writes the seed corpus of the fuzzers into a directory (committed under
// tests/fuzz/corpus/): real frames and payloads of every message, and a
// request sequence that uploads a task, starts and streams measurements.
//   fuzz_seed_corpus tests/fuzz/corpus
#include "vf/protocol/frame.hpp"
#include "vf/protocol/messages.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace {

using Bytes = std::vector<std::uint8_t>;
using namespace vf::protocol;

void write(const std::string& path, const Bytes& b) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    std::perror(path.c_str());
    return;
  }
  (void)std::fwrite(b.data(), 1, b.size(), f);
  (void)std::fclose(f);
}

template <class M>
Bytes payload(const M& m) {
  std::uint8_t p[kMaxPayload];
  const std::size_t n = encode_payload(m, p);
  return Bytes(p, p + n);
}

template <class M>
Bytes wire(const M& m, std::uint16_t seq) {
  MessageEncoder e;
  e.set_next_sequence(seq);
  std::uint8_t w[kMaxWireFrame];
  const std::size_t n = e.encode(m, w, sizeof w);
  return Bytes(w, w + n);
}

// The index of an id in fuzz_payloads' table.
std::uint8_t id_index(MessageId id) {
  const std::uint8_t ids[] = {0x01, 0x02, 0x10, 0x11, 0x12, 0x13, 0x14, 0x20, 0x21, 0x30, 0x31};
  for (std::uint8_t i = 0; i < sizeof ids; ++i) {
    if (ids[i] == static_cast<std::uint8_t>(id)) return i;
  }
  return 0;
}

struct Samples {
  Command start;
  ParamSet params;
  TaskUpload begin, segment, vertices, commit;
  TrackerMeasurement measurement;
  CameraCalibration camera;
  Telemetry telemetry;
  FaultReport fault;
  Ack ack;
  Nack nack;
  HilActuation actuation;
  HilSensing sensing;
  HilConfigImage config_image;
  HilPath hil_path;
  HilStart hil_start;
  HilReady hil_ready;
  Samples() {
    config_image.count = 4;
    hil_path.count = 2;
    hil_start.image_size = 1870;
    start.command = static_cast<std::uint8_t>(CommandCode::Start);
    params.count = 2;
    params.entries[0] = {static_cast<std::uint8_t>(ParamId::AdmittanceC), 0.004F};
    params.entries[1] = {static_cast<std::uint8_t>(ParamId::CTau), 0.3F};
    begin.part = static_cast<std::uint8_t>(TaskPart::Begin);
    begin.header.segment_count = 1;
    begin.header.vertex_count = 2;
    begin.header.c = 0.005F;
    segment.part = static_cast<std::uint8_t>(TaskPart::Segment);
    segment.segment.kind = static_cast<std::uint8_t>(WireFixtureKind::Curve);
    segment.segment.c_tau = 0.3F;
    segment.segment.k_d = 300;
    vertices.part = static_cast<std::uint8_t>(TaskPart::Vertices);
    vertices.chunk_count = 2;
    vertices.vertices[1][0] = 0.05F;
    commit.part = static_cast<std::uint8_t>(TaskPart::Commit);
    commit.vertex_crc = vertex_crc(kCrcInit, vertices.vertices, 2);
    measurement.sequence = 1;
    measurement.point[0] = 0.01F;
    measurement.tangent[0] = 1;
    camera.metres_per_pixel = 1e-4F;
    telemetry.tick = 5;
    fault.code = 7;
    nack.reason = 3;
    actuation.duty[0] = 0.5F;
    sensing.force_channels = 6;
  }
};

// One fuzz_requests record: kind, length, payload.
void record(Bytes& out, std::uint8_t kind, const Bytes& p) {
  out.push_back(kind);
  out.push_back(static_cast<std::uint8_t>(p.size()));
  out.insert(out.end(), p.begin(), p.end());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seed_corpus DIR (with protocol/, payloads/, requests/)\n");
    return 2;
  }
  const std::string dir = argv[1];
  const Samples s;
  // fuzz_protocol: a stream of every message, with garbage and a cut frame.
  Bytes stream;
  auto add = [&stream](const Bytes& b) { stream.insert(stream.end(), b.begin(), b.end()); };
  add(wire(s.start, 1));
  add(wire(s.params, 2));
  add(wire(s.begin, 3));
  add(wire(s.segment, 4));
  add(wire(s.vertices, 5));
  add(wire(s.commit, 6));
  add(wire(s.measurement, 7));
  add(wire(s.camera, 8));
  write(dir + "/protocol/stream", stream);
  Bytes noisy = wire(s.telemetry, 9);
  noisy.insert(noisy.begin(), {0x13, 0x37, 0x00, 0xFF, 0x02});
  const Bytes cut = wire(s.fault, 10);
  noisy.insert(noisy.end(), cut.begin(), cut.begin() + static_cast<std::ptrdiff_t>(cut.size() / 2));
  noisy.push_back(0);
  add(wire(s.ack, 11));
  write(dir + "/protocol/noisy", noisy);
  write(dir + "/protocol/hil", [&] {
    Bytes b = wire(s.actuation, 12);
    const Bytes h = wire(s.sensing, 13);
    b.insert(b.end(), h.begin(), h.end());
    return b;
  }());
  // fuzz_payloads: id index + payload of each message.
  auto seed = [&dir](const char* name, MessageId id, const Bytes& p) {
    Bytes b = {id_index(id)};
    b.insert(b.end(), p.begin(), p.end());
    write(dir + "/payloads/" + name, b);
  };
  seed("ack", MessageId::Ack, payload(s.ack));
  seed("nack", MessageId::Nack, payload(s.nack));
  seed("command", MessageId::Command, payload(s.start));
  seed("params", MessageId::ParamSet, payload(s.params));
  seed("task_begin", MessageId::TaskUpload, payload(s.begin));
  seed("task_segment", MessageId::TaskUpload, payload(s.segment));
  seed("task_vertices", MessageId::TaskUpload, payload(s.vertices));
  seed("task_commit", MessageId::TaskUpload, payload(s.commit));
  seed("measurement", MessageId::TrackerMeasurement, payload(s.measurement));
  seed("camera", MessageId::CameraCalibration, payload(s.camera));
  seed("telemetry", MessageId::Telemetry, payload(s.telemetry));
  seed("fault", MessageId::FaultReport, payload(s.fault));
  seed("actuation", MessageId::HilActuation, payload(s.actuation));
  seed("sensing", MessageId::HilSensing, payload(s.sensing));
  seed("config_image", MessageId::HilConfigImage, payload(s.config_image));
  seed("hil_path", MessageId::HilPath, payload(s.hil_path));
  seed("hil_start", MessageId::HilStart, payload(s.hil_start));
  seed("hil_ready", MessageId::HilReady, payload(s.hil_ready));
  // fuzz_requests: upload, start, run with measurements and a parameter change.
  Bytes run;
  record(run, 1, payload(s.begin));
  record(run, 1, payload(s.segment));
  record(run, 1, payload(s.vertices));
  record(run, 1, payload(s.commit));
  record(run, 2, payload(s.start));
  for (int k = 0; k < 4; ++k) record(run, 5, {1, 0, 0, 10, 5, 0});
  TrackerMeasurement m = s.measurement;
  for (std::uint32_t k = 0; k < 4; ++k) {
    m.sequence = k + 1;
    m.capture_time_us = 1000U * k;
    record(run, 3, payload(m));
  }
  record(run, 0, payload(s.params));
  write(dir + "/requests/run", run);
  Bytes camera_first;
  record(camera_first, 4, payload(s.camera));
  record(camera_first, 2, payload(s.start));
  record(camera_first, 3, payload(s.measurement));
  write(dir + "/requests/camera", camera_first);
  // Passivity cases (fuzz_passivity): byte 0 bit 0 allows out-of-range
  // draws; 8 more bytes seed the draws. Four in range, four not.
  for (std::uint8_t index = 0; index < 8; ++index) {
    Bytes input{static_cast<std::uint8_t>(index < 4 ? 0 : 1)};
    for (std::uint8_t byte = 0; byte < 8; ++byte) input.push_back(static_cast<std::uint8_t>(0x9E * (index + 1) + 0x37 * byte));
    write(dir + "/passivity/case" + std::to_string(index), input);
  }
  return 0;
}
