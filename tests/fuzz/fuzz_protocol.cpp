// libFuzzer: the incremental frame decoder on raw bytes. Whatever arrives,
// the decoder never reads or writes out of bounds (ASan), never invokes
// undefined behaviour (UBSan), accounts for every byte, and a frame it
// accepts has a consistent view: a payload inside its buffer, of a size the
// message id allows, and a payload decoder that does not crash on it.
#include "vf/protocol/frame.hpp"
#include "vf/protocol/messages.hpp"

#include <cstdlib>

namespace {

template <class M>
void try_decode(const vf::protocol::FrameView& f) {
  M m;
  (void)vf::protocol::decode_message(f, m);
}

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vf::protocol;
  static FrameDecoder decoder;  // kept across inputs: resynchronisation is exercised too
  const DecoderCounters before = decoder.counters();
  std::uint32_t frames = 0;
  for (std::size_t i = 0; i < size; ++i) {
    if (!decoder.push(data[i])) continue;
    ++frames;
    const FrameView& f = decoder.frame();
    check(f.version == kProtocolVersion);
    check(is_known_message(f.id));
    check(payload_size_allowed(f.id, f.payload_size));
    check(f.payload_size <= kMaxPayload);
    try_decode<Ack>(f);
    try_decode<Nack>(f);
    try_decode<Command>(f);
    try_decode<ParamSet>(f);
    try_decode<TaskUpload>(f);
    try_decode<TrackerMeasurement>(f);
    try_decode<CameraCalibration>(f);
    try_decode<Telemetry>(f);
    try_decode<FaultReport>(f);
    try_decode<HilActuation>(f);
    try_decode<HilSensing>(f);
    try_decode<HilConfigImage>(f);
    try_decode<HilPath>(f);
    try_decode<HilStart>(f);
    try_decode<HilReady>(f);
  }
  // Counters only grow (saturating), and every accepted frame was counted.
  const DecoderCounters& after = decoder.counters();
  check(after.frames_ok >= before.frames_ok);
  check(after.frames_ok - before.frames_ok == frames || after.frames_ok == 0xFFFFFFFFU);
  check(after.dropped() >= before.dropped());
  return 0;
}
