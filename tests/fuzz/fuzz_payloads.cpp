// libFuzzer: frames assembled with a valid CRC and COBS, so that every input
// reaches the payload decoders (raw bytes almost never pass the CRC). Input:
// one byte picks the message id, the rest is the payload. A payload that
// decodes must re-encode to a payload that decodes to the same bytes again
// (the one field list drives both directions).
#include "vf/protocol/frame.hpp"
#include "vf/protocol/messages.hpp"

#include <cstdlib>
#include <cstring>

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

template <class M>
void round_trip(const vf::protocol::FrameView& f) {
  M m;
  if (!vf::protocol::decode_message(f, m)) return;
  std::uint8_t once[vf::protocol::kMaxPayload];
  const std::size_t n = vf::protocol::encode_payload(m, once);
  check(n > 0);
  M again;
  check(vf::protocol::decode_payload(once, n, again));
  std::uint8_t twice[vf::protocol::kMaxPayload];
  const std::size_t k = vf::protocol::encode_payload(again, twice);
  check(k == n && std::memcmp(once, twice, n) == 0);
}

constexpr std::uint8_t kIds[] = {0x01, 0x02, 0x10, 0x11, 0x12, 0x13, 0x14, 0x20, 0x21, 0x30, 0x31};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vf::protocol;
  if (size < 1) return 0;
  const std::uint8_t id = kIds[data[0] % sizeof kIds];
  const std::size_t payload_size = size - 1 > kMaxPayload ? kMaxPayload : size - 1;
  std::uint8_t wire[kMaxWireFrame];
  const std::size_t n = encode_frame(id, static_cast<std::uint16_t>(size), data + 1, payload_size, wire, sizeof wire);
  check(n > 0);
  FrameDecoder decoder;
  bool accepted = false;
  for (std::size_t i = 0; i < n; ++i) accepted = decoder.push(wire[i]) || accepted;
  // A valid CRC: accepted exactly when the id allows this payload size.
  check(accepted == payload_size_allowed(id, payload_size));
  if (!accepted) return 0;
  const FrameView& f = decoder.frame();
  check(f.id == id && f.payload_size == payload_size && std::memcmp(f.payload, data + 1, payload_size) == 0);
  round_trip<Ack>(f);
  round_trip<Nack>(f);
  round_trip<Command>(f);
  round_trip<ParamSet>(f);
  round_trip<TaskUpload>(f);
  round_trip<TrackerMeasurement>(f);
  round_trip<CameraCalibration>(f);
  round_trip<Telemetry>(f);
  round_trip<FaultReport>(f);
  round_trip<HilActuation>(f);
  round_trip<HilSensing>(f);
  round_trip<HilConfigImage>(f);
  round_trip<HilPath>(f);
  round_trip<HilStart>(f);
  round_trip<HilReady>(f);
  return 0;
}
