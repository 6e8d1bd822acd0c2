// The framed protocol: CRC, COBS, the incremental decoder (garbage, chunking,
// cut frames, bad CRC / length / version / id), sequence numbers across the
// wrap, a round trip of every message, and the worked examples of
// docs/protocol.md.
#include "vf/protocol/crc16.hpp"
#include "vf/saturating.hpp"
#include "vf/protocol/messages.hpp"

#include "support/frames.hpp"
#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

using namespace vf::protocol;
using vf_test::Bytes;

namespace {

// A raw frame with any version, id and payload: what a broken or foreign
// sender might put on the wire.
Bytes raw_wire(std::uint8_t version, std::uint8_t id, std::uint16_t seq, const Bytes& payload,
               bool corrupt_crc = false) {
  Bytes raw = {version, id, static_cast<std::uint8_t>(seq & 0xFF), static_cast<std::uint8_t>(seq >> 8)};
  raw.insert(raw.end(), payload.begin(), payload.end());
  std::uint16_t crc = crc16(raw.data(), raw.size());
  if (corrupt_crc) crc = static_cast<std::uint16_t>(crc ^ 0x0100);
  raw.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  raw.push_back(static_cast<std::uint8_t>(crc >> 8));
  Bytes wire(cobs_max_encoded_size(raw.size()) + 1);
  const std::size_t n = cobs_encode(raw.data(), raw.size(), wire.data(), wire.size());
  wire.resize(n);
  wire.push_back(0);
  return wire;
}

Command command(CommandCode c) {
  Command m;
  m.command = static_cast<std::uint8_t>(c);
  return m;
}

Telemetry sample_telemetry(vf_test::Rng& rng) {
  Telemetry t;
  t.tick = static_cast<std::uint32_t>(rng.next());
  t.time_us = rng.next();
  t.run_state = 2;
  t.mode = 3;
  t.flags = 0x1B;
  t.segment_index = 4;
  t.faults = 0x11;
  for (int i = 0; i < 3; ++i) {
    t.x_m[i] = rng.uniform(-1, 1);
    t.v_mps[i] = rng.uniform(-1, 1);
    t.f_n[i] = rng.uniform(-1, 1);
    t.v_cmd_mps[i] = rng.uniform(-1, 1);
    t.error_m[i] = rng.uniform(-1, 1);
    t.x_d_m[i] = rng.uniform(-1, 1);
    t.duty[i] = rng.uniform(-1, 1);
  }
  t.k_f = 1.5F;
  t.c_tau_eff = 0.25F;
  t.s_hat_m = 0.0625F;
  t.vision_sequence = 77;
  t.vision_age_s = 0.033F;
  t.frames_dropped = 9;
  t.path_vertices = 1024;
  return t;
}

// Encodes, decodes and encodes again: the same bytes prove that decoding
// recovered every field the encoding carried.
template <class M>
M round_trip(const M& m) {
  const Bytes wire = vf_test::frame_of(m, 0xBEEF);
  FrameDecoder d;
  const auto frames = vf_test::decode_all(d, wire);
  CHECK_EQUAL(1U, frames.size());
  CHECK_EQUAL(static_cast<unsigned>(M::kId), frames[0].id);
  CHECK_EQUAL(0xBEEFU, frames[0].sequence);
  M back;
  CHECK_TRUE(vf_test::payload_as(frames[0], back));
  std::uint8_t a[kMaxPayload];
  std::uint8_t b[kMaxPayload];
  const std::size_t na = encode_payload(m, a);
  const std::size_t nb = encode_payload(back, b);
  CHECK_EQUAL(na, nb);
  MEMCMP_EQUAL(a, b, na);
  CHECK_TRUE(payload_size_allowed(static_cast<std::uint8_t>(M::kId), na));
  return back;
}

Bytes hex_block_after(const std::string& doc, const std::string& marker) {
  const std::size_t at = doc.find(marker);
  CHECK_TRUE_TEXT(at != std::string::npos, marker.c_str());
  const std::size_t open = doc.find("```", at);
  const std::size_t body = doc.find('\n', open) + 1;
  const std::size_t close = doc.find("```", body);
  std::istringstream in(doc.substr(body, close - body));
  Bytes out;
  std::string tok;
  while (in >> tok) out.push_back(static_cast<std::uint8_t>(std::stoul(tok, nullptr, 16)));
  return out;
}

}  // namespace

// Feeds `stream` to a new decoder in chunks of 1..max_chunk bytes through
// `decode` (decoder, bytes, size: the frames completed) and checks that the
// frames are `expected`; returns the decoder's counters.
template <class Decode>
DecoderCounters decode_in_chunks(vf_test::Rng& rng, const Bytes& stream, std::size_t max_chunk,
                                 const std::vector<vf_test::DecodedFrame>& expected, Decode decode) {
  FrameDecoder d;
  std::vector<vf_test::DecodedFrame> got;
  std::size_t at = 0;
  while (at < stream.size()) {
    std::size_t chunk = 1 + rng.next() % max_chunk;
    if (chunk > stream.size() - at) chunk = stream.size() - at;
    const auto part = decode(d, stream.data() + at, chunk);
    got.insert(got.end(), part.begin(), part.end());
    at += chunk;
  }
  CHECK_EQUAL(expected.size(), got.size());
  for (std::size_t i = 0; i < got.size() && i < expected.size(); ++i) {
    CHECK_EQUAL(expected[i].sequence, got[i].sequence);
    CHECK_TRUE(expected[i].payload == got[i].payload);
  }
  return d.counters();
}

TEST_GROUP(Protocol){};

TEST(Protocol, testThatCrc16Mcrf4xxOfCheckStringIs6F91) {
  const char* check = "123456789";
  CHECK_EQUAL(0x6F91, crc16(reinterpret_cast<const std::uint8_t*>(check), 9));
  // Continuing over a split gives the same value.
  const std::uint16_t part = crc16(reinterpret_cast<const std::uint8_t*>(check), 4);
  CHECK_EQUAL(0x6F91, crc16_update(part, reinterpret_cast<const std::uint8_t*>(check) + 4, 5));
}

TEST(Protocol, testThatCobsMatchesKnownVectors) {
  std::uint8_t out[600];
  const std::uint8_t zero[] = {0x00};
  CHECK_EQUAL(2U, cobs_encode(zero, 1, out, sizeof out));
  CHECK_EQUAL(0x01, out[0]);
  CHECK_EQUAL(0x01, out[1]);
  const std::uint8_t mixed[] = {0x11, 0x22, 0x00, 0x33};
  CHECK_EQUAL(5U, cobs_encode(mixed, 4, out, sizeof out));
  const std::uint8_t expect_mixed[] = {0x03, 0x11, 0x22, 0x02, 0x33};
  MEMCMP_EQUAL(expect_mixed, out, 5);
  // 254 non-zero bytes: one full block, and no trailing code byte.
  std::uint8_t run[255];
  for (int i = 0; i < 255; ++i) run[i] = static_cast<std::uint8_t>(i + 1);
  CHECK_EQUAL(255U, cobs_encode(run, 254, out, sizeof out));
  CHECK_EQUAL(0xFF, out[0]);
  CHECK_EQUAL(0xFE, out[254]);
  // 255 bytes: a full block, then a block of one.
  CHECK_EQUAL(257U, cobs_encode(run, 255, out, sizeof out));
  CHECK_EQUAL(0x02, out[255]);
  // Too small an output is refused, not overrun.
  CHECK_EQUAL(0U, cobs_encode(run, 255, out, 256));
}

TEST(Protocol, testThatEveryMessageRoundTrips) {
  vf_test::Rng rng(4);
  Ack ack;
  ack.acked_id = 0x12;
  ack.acked_sequence = 65535;
  CHECK_EQUAL(65535U, round_trip(ack).acked_sequence);

  Nack nack;
  nack.acked_id = 0x11;
  nack.acked_sequence = 3;
  nack.reason = static_cast<std::uint8_t>(NackReason::UnknownParam);
  nack.detail = 7;
  CHECK_EQUAL(7U, round_trip(nack).detail);

  CHECK_EQUAL(4U, round_trip(command(CommandCode::ClearFault)).command);

  ParamSet ps;
  ps.count = kMaxParamsPerMessage;
  for (std::uint8_t i = 0; i < ps.count; ++i) ps.entries[i] = {static_cast<std::uint8_t>(i + 1), rng.uniform(-5, 5)};
  const ParamSet ps_back = round_trip(ps);
  CHECK_EQUAL(16U, ps_back.count);
  CHECK_EQUAL(ps.entries[15].value, ps_back.entries[15].value);

  TaskUpload begin;
  begin.part = static_cast<std::uint8_t>(TaskPart::Begin);
  begin.header.task_id = 42;
  begin.header.segment_count = 2;
  begin.header.vertex_count = 1000;
  begin.header.c = 0.005F;
  begin.header.v_max = 0.01F;
  const TaskUpload begin_back = round_trip(begin);
  CHECK_EQUAL(1000U, begin_back.header.vertex_count);
  CHECK_EQUAL(0.01F, begin_back.header.v_max);

  TaskUpload seg;
  seg.part = static_cast<std::uint8_t>(TaskPart::Segment);
  seg.segment.index = 1;
  seg.segment.kind = static_cast<std::uint8_t>(WireFixtureKind::Cone);
  seg.segment.geometry[3] = 8.13F;
  seg.segment.tolerance_m = 5e-6F;
  const TaskUpload seg_back = round_trip(seg);
  CHECK_EQUAL(8.13F, seg_back.segment.geometry[3]);
  CHECK_EQUAL(5e-6F, seg_back.segment.tolerance_m);

  TaskUpload chunk;
  chunk.part = static_cast<std::uint8_t>(TaskPart::Vertices);
  chunk.first_vertex = 32;
  chunk.chunk_count = kMaxVerticesPerChunk;
  for (auto& v : chunk.vertices) {
    for (float& x : v) x = rng.uniform(-0.1F, 0.1F);
  }
  const TaskUpload chunk_back = round_trip(chunk);
  CHECK_EQUAL(chunk.vertices[15][2], chunk_back.vertices[15][2]);

  TaskUpload commit;
  commit.part = static_cast<std::uint8_t>(TaskPart::Commit);
  commit.task_id = 42;
  commit.vertex_crc = 0xABCD;
  CHECK_EQUAL(0xABCDU, round_trip(commit).vertex_crc);

  TrackerMeasurement tm;
  tm.sequence = 0xFFFFFFFFU;
  tm.capture_time_us = 0x0123456789ABCDEFULL;
  tm.frame = static_cast<std::uint8_t>(MeasurementFrame::Pixels);
  tm.flags = kHasHalfWidth;
  tm.point[0] = 320.5F;
  tm.tangent[1] = -1;
  tm.half_width = 25.8F;
  const TrackerMeasurement tm_back = round_trip(tm);
  CHECK_EQUAL(0x0123456789ABCDEFULL, tm_back.capture_time_us);
  CHECK_EQUAL(-1.0F, tm_back.tangent[1]);

  CameraCalibration cal;
  cal.metres_per_pixel = 6.6e-5F;
  cal.rotation[1] = -1;
  cal.offset_m[2] = 0.2F;
  CHECK_EQUAL(-1.0F, round_trip(cal).rotation[1]);

  const Telemetry t = sample_telemetry(rng);
  const Telemetry t_back = round_trip(t);
  CHECK_EQUAL(t.time_us, t_back.time_us);
  CHECK_EQUAL(t.duty[2], t_back.duty[2]);
  CHECK_EQUAL(1024U, t_back.path_vertices);

  FaultReport fr;
  fr.tick = 99;
  fr.code = 3;
  fr.axis = 1;
  fr.value = -2.5F;
  fr.latched = 0x8;
  CHECK_EQUAL(-2.5F, round_trip(fr).value);

  HilActuation ha;
  ha.tick = 5;
  ha.flags = kHilEnabled;
  ha.duty[1] = -0.75F;
  CHECK_EQUAL(-0.75F, round_trip(ha).duty[1]);

  HilSensing hs;
  hs.tick = 5;
  hs.encoder_counts[2] = 0xFFFF0000U;
  hs.force_channels = 6;
  hs.force_codes[5] = -32768;
  const HilSensing hs_back = round_trip(hs);
  CHECK_EQUAL(0xFFFF0000U, hs_back.encoder_counts[2]);
  CHECK_EQUAL(-32768, hs_back.force_codes[5]);
}

TEST(Protocol, testThatHilMessagesRoundTripEveryField) {
  HilActuation ha;
  ha.tick = 0xA1B2C3D4U;
  ha.flags = kHilEnabled | kHilReached;
  ha.run_state = 2;
  ha.mode = 7;
  ha.task_segment = 3;
  ha.faults = 0x80000001U;
  ha.host_tx_bytes = 123456789U;
  ha.hil_frames_dropped = 42;
  ha.duty[0] = 1.0F;
  ha.duty[2] = -1.0F;
  const HilActuation a = round_trip(ha);
  CHECK_EQUAL(ha.tick, a.tick);
  CHECK_EQUAL(ha.flags, a.flags);
  CHECK_EQUAL(2U, a.run_state);
  CHECK_EQUAL(7U, a.mode);
  CHECK_EQUAL(3U, a.task_segment);
  CHECK_EQUAL(ha.faults, a.faults);
  CHECK_EQUAL(ha.host_tx_bytes, a.host_tx_bytes);
  CHECK_EQUAL(42U, a.hil_frames_dropped);
  CHECK_EQUAL(-1.0F, a.duty[2]);

  HilSensing hs;
  hs.tick = 9;
  hs.time_us = 0x0102030405060708ULL;
  hs.host_rx_bytes = 77;
  const HilSensing s = round_trip(hs);
  CHECK_EQUAL(hs.time_us, s.time_us);
  CHECK_EQUAL(77U, s.host_rx_bytes);

  HilConfigImage ci;
  ci.offset = 448;
  ci.count = static_cast<std::uint8_t>(kMaxConfigChunk);
  for (std::size_t i = 0; i < kMaxConfigChunk; ++i) ci.data[i] = static_cast<std::uint8_t>(i * 7);
  const HilConfigImage c = round_trip(ci);
  CHECK_EQUAL(448U, c.offset);
  CHECK_EQUAL(kMaxConfigChunk, c.count);
  MEMCMP_EQUAL(ci.data, c.data, kMaxConfigChunk);

  HilPath hp;
  hp.first_vertex = 1008;
  hp.count = 2;
  hp.vertices[1][2] = 0.25F;
  const HilPath p = round_trip(hp);
  CHECK_EQUAL(1008U, p.first_vertex);
  CHECK_EQUAL(2U, p.count);
  CHECK_EQUAL(0.25F, p.vertices[1][2]);

  HilStart st;
  st.mode = static_cast<std::uint8_t>(HilMode::FreeRunning);
  st.image_size = 2900;
  st.image_crc = 0xBEEF;
  st.vertex_count = 1024;
  st.vertex_crc = 0x1234;
  st.timeout_us = 250000;
  const HilStart b = round_trip(st);
  CHECK_EQUAL(st.mode, b.mode);
  CHECK_EQUAL(2900U, b.image_size);
  CHECK_EQUAL(0xBEEFU, b.image_crc);
  CHECK_EQUAL(1024U, b.vertex_count);
  CHECK_EQUAL(0x1234U, b.vertex_crc);
  CHECK_EQUAL(250000U, b.timeout_us);

  HilReady r;
  r.result = static_cast<std::uint8_t>(HilResult::Rejected);
  r.detail = 5;
  r.text[0] = 'k';
  r.text[kHilReadyTextSize - 1] = 'z';
  const HilReady rb = round_trip(r);
  CHECK_EQUAL(r.result, rb.result);
  CHECK_EQUAL(5U, rb.detail);
  MEMCMP_EQUAL(r.text, rb.text, kHilReadyTextSize);
}

TEST(Protocol, testThatHilChunksRefuseAnEmptyOrOversizedCount) {
  std::uint8_t buf[kMaxPayload];
  HilConfigImage ci;
  ci.count = 0;
  CHECK_EQUAL(0U, encode_payload(ci, buf));  // an empty chunk is a caller bug
  HilPath hp;
  hp.count = static_cast<std::uint8_t>(kMaxVerticesPerChunk + 1);
  CHECK_EQUAL(0U, encode_payload(hp, buf));
  const std::uint8_t empty_chunk[3] = {0, 0, 0};
  HilConfigImage back;
  CHECK_FALSE(decode_payload(empty_chunk, sizeof empty_chunk, back));
}

TEST(Protocol, testThatPayloadDecodersRefuseInconsistentPayloads) {
  ParamSet ps;
  ps.count = 2;
  std::uint8_t buf[kMaxPayload];
  const std::size_t n = encode_payload(ps, buf);
  CHECK_EQUAL(11U, n);
  ParamSet back;
  CHECK_FALSE(decode_payload(buf, n - 1, back));  // count says 2 entries, 1.8 present
  buf[0] = 17;                                    // beyond the maximum count
  CHECK_FALSE(decode_payload(buf, n, back));
  const std::uint8_t unknown_part[] = {9, 0, 0, 0, 0};
  TaskUpload tu;
  CHECK_FALSE(decode_payload(unknown_part, sizeof unknown_part, tu));
  // A count beyond the maximum is never encoded either.
  ps.count = 17;
  CHECK_EQUAL(0U, encode_payload(ps, buf));
}

TEST(Protocol, testThatFrameLayerAllowsOnlyEachIdsPayloadSizes) {
  CHECK_TRUE(payload_size_allowed(0x10, 1));
  CHECK_FALSE(payload_size_allowed(0x10, 2));
  CHECK_TRUE(payload_size_allowed(0x20, 132));
  CHECK_FALSE(payload_size_allowed(0x20, 131));
  CHECK_FALSE(payload_size_allowed(0x12, 4 + 12 * 17));
  CHECK_FALSE(is_known_message(0x7F));
}

TEST(Protocol, testThatBadCrcVersionLengthAndIdAreDroppedAndCounted) {
  FrameDecoder d;
  Bytes stream;
  const Bytes good = vf_test::frame_of(command(CommandCode::Start), 1);
  stream.insert(stream.end(), good.begin(), good.end());
  const Bytes bad_crc = raw_wire(kProtocolVersion, 0x10, 2, {1}, true);
  stream.insert(stream.end(), bad_crc.begin(), bad_crc.end());
  const Bytes bad_version = raw_wire(2, 0x10, 3, {1});
  stream.insert(stream.end(), bad_version.begin(), bad_version.end());
  const Bytes bad_length = raw_wire(kProtocolVersion, 0x10, 4, {1, 2});
  stream.insert(stream.end(), bad_length.begin(), bad_length.end());
  const Bytes bad_id = raw_wire(kProtocolVersion, 0x7F, 5, {1});
  stream.insert(stream.end(), bad_id.begin(), bad_id.end());
  const Bytes too_short = {0x02, 0x01, 0x00};
  stream.insert(stream.end(), too_short.begin(), too_short.end());
  stream.insert(stream.end(), good.begin(), good.end());
  const auto frames = vf_test::decode_all(d, stream);
  CHECK_EQUAL(2U, frames.size());
  const DecoderCounters& c = d.counters();
  CHECK_EQUAL(2U, c.frames_ok);
  CHECK_EQUAL(1U, c.crc_errors);
  CHECK_EQUAL(1U, c.version_errors);
  CHECK_EQUAL(2U, c.length_errors);
  CHECK_EQUAL(1U, c.unknown_id_errors);
  CHECK_EQUAL(5U, c.dropped());
}

TEST(Protocol, testThatGarbageBetweenFramesNeverLosesAFrameAfterADelimiter) {
  vf_test::Rng rng(11);
  Bytes stream;
  int sent = 0;
  for (int i = 0; i < 300; ++i) {
    const std::size_t garbage = rng.next() % 300;
    for (std::size_t k = 0; k < garbage; ++k) stream.push_back(static_cast<std::uint8_t>(rng.next()));
    stream.push_back(0x00);  // the sender's flush after noise
    vf_test::append_frame(stream, sample_telemetry(rng), static_cast<std::uint16_t>(i));
    ++sent;
  }
  FrameDecoder d;
  const auto frames = vf_test::decode_all(d, stream);
  std::size_t telemetry = 0;
  for (const auto& f : frames) {
    Telemetry t;
    if (vf_test::payload_as(f, t)) ++telemetry;
  }
  CHECK_EQUAL(static_cast<std::size_t>(sent), telemetry);
  CHECK_TRUE(d.counters().dropped() > 200);
}

TEST(Protocol, testThatAnyChunkSplittingGivesTheSameFrames) {
  vf_test::Rng rng(12);
  Bytes stream;
  for (int i = 0; i < 50; ++i) {
    vf_test::append_frame(stream, sample_telemetry(rng), static_cast<std::uint16_t>(i));
    stream.push_back(static_cast<std::uint8_t>(rng.next()));  // a stray byte, then noise handling
    stream.push_back(0x00);
  }
  FrameDecoder whole;
  const auto expected = vf_test::decode_all(whole, stream);
  CHECK_EQUAL(50U, expected.size());
  for (int trial = 0; trial < 50; ++trial) {
    const DecoderCounters c = decode_in_chunks(rng, stream, 64, expected, [](FrameDecoder& d, const std::uint8_t* data,
                                                                            std::size_t size) {
      return vf_test::decode_all(d, data, size);
    });
    CHECK_EQUAL(whole.counters().dropped(), c.dropped());
  }
}

// The decoder's bulk push() (what the host link uses) sees the same frames
// and counts the same errors as one byte at a time, on a stream of good
// frames, corrupted ones, cut ones and noise, fed in chunks of any size.
TEST(Protocol, testThatBulkPushAgreesWithBytePushOnAnyStream) {
  vf_test::Rng rng(31);
  Bytes stream;
  for (int i = 0; i < 200; ++i) {
    Bytes frame;
    vf_test::append_frame(frame, sample_telemetry(rng), static_cast<std::uint16_t>(i));
    switch (rng.next() % 4) {
      case 0: frame[1 + rng.next() % (frame.size() - 2)] ^= 0x10; break;  // a flipped bit
      case 1: frame.resize(frame.size() / 2); break;                     // cut short
      default: break;
    }
    stream.insert(stream.end(), frame.begin(), frame.end());
    if (rng.next() % 3 == 0) stream.push_back(static_cast<std::uint8_t>(rng.next()));
    if (rng.next() % 5 == 0) stream.push_back(0x00);
  }
  FrameDecoder bytewise;
  const auto expected = vf_test::decode_all(bytewise, stream);
  CHECK_TRUE(expected.size() > 50);
  CHECK_TRUE(bytewise.counters().crc_errors > 0 && bytewise.counters().cobs_errors + bytewise.counters().length_errors > 0);
  for (int trial = 0; trial < 20; ++trial) {
    const DecoderCounters c = decode_in_chunks(rng, stream, 300, expected, [](FrameDecoder& d, const std::uint8_t* data,
                                                                             std::size_t size) {
      std::vector<vf_test::DecodedFrame> frames;
      std::size_t used = 0;
      while (used < size) {
        bool done = false;
        const std::size_t n = d.push(data + used, size - used, done);
        CHECK_TRUE(n >= 1 && n <= size - used);
        used += n;
        if (done) {
          const FrameView& f = d.frame();
          frames.push_back({f.id, f.sequence, Bytes(f.payload, f.payload + f.payload_size)});
        } else {
          CHECK_EQUAL(size, used);  // without a frame, all of it is consumed
        }
      }
      return frames;
    });
    CHECK_EQUAL(bytewise.counters().frames_ok, c.frames_ok);
    CHECK_EQUAL(bytewise.counters().crc_errors, c.crc_errors);
    CHECK_EQUAL(bytewise.counters().cobs_errors, c.cobs_errors);
    CHECK_EQUAL(bytewise.counters().length_errors, c.length_errors);
  }
}

namespace {

// The frame layer as docs/protocol.md states it, a byte at a time and
// without regard to cost: the bytes since the last delimiter are
// COBS-decoded whole, then checked in the order the decoder counts them
// (cut, length, CRC, version, id, the id's payload size).
struct ReferenceDecoder {
  Bytes encoded;
  DecoderCounters counters;
  std::vector<vf_test::DecodedFrame> frames;

  void push(std::uint8_t b) {
    if (b != 0) {
      encoded.push_back(b);
      return;
    }
    const Bytes e = encoded;
    encoded.clear();
    if (e.empty()) return;
    Bytes raw;
    std::size_t i = 0;
    bool cut = false;
    while (i < e.size()) {
      const std::size_t end = i + e[i];
      if (end > e.size()) {
        cut = true;
        break;
      }
      raw.insert(raw.end(), e.begin() + static_cast<std::ptrdiff_t>(i) + 1, e.begin() + static_cast<std::ptrdiff_t>(end));
      if (e[i] != 0xFF && end < e.size()) raw.push_back(0);
      i = end;
    }
    if (cut) {
      ++counters.cobs_errors;
    } else if (raw.size() > kMaxFrame || raw.size() < kHeaderSize + kCrcSize) {
      ++counters.length_errors;
    } else if (crc16(raw.data(), raw.size()) != 0) {
      ++counters.crc_errors;
    } else if (raw[0] != kProtocolVersion) {
      ++counters.version_errors;
    } else if (!is_known_message(raw[1])) {
      ++counters.unknown_id_errors;
    } else if (!payload_size_allowed(raw[1], raw.size() - kHeaderSize - kCrcSize)) {
      ++counters.length_errors;
    } else {
      ++counters.frames_ok;
      frames.push_back({raw[1], static_cast<std::uint16_t>(raw[2] | (raw[3] << 8)),
                        Bytes(raw.begin() + kHeaderSize, raw.end() - kCrcSize)});
    }
  }
};

}  // namespace

// The decoder agrees with the reference on every frame and every counter,
// fed in chunks of any size, on a stream of good frames of every size,
// frames with flipped bits or cut short, 254-byte COBS blocks, frames over
// kMaxFrame, empty frames, and noise with and without zeros.
TEST(Protocol, testThatTheDecoderAgreesWithTheReferenceOnAnyStream) {
  vf_test::Rng rng(53);
  Bytes stream;
  for (int i = 0; i < 3000; ++i) {
    Bytes piece;
    switch (rng.next() % 8) {
      case 0:
      case 1: {
        Bytes payload(rng.next() % (kMaxPayload + 3));
        for (auto& b : payload) b = rng.next() % 3 == 0 ? 0 : static_cast<std::uint8_t>(rng.next());
        const std::uint8_t id = rng.next() % 4 == 0 ? static_cast<std::uint8_t>(rng.next()) : 0x11;  // ParamSet: sizes 1..81
        piece = raw_wire(rng.next() % 16 == 0 ? 2 : kProtocolVersion, id, static_cast<std::uint16_t>(i), payload,
                         rng.next() % 8 == 0);
        break;
      }
      case 2:
        vf_test::append_frame(piece, sample_telemetry(rng), static_cast<std::uint16_t>(i));
        if (rng.next() % 2 == 0) piece[1 + rng.next() % (piece.size() - 2)] ^= static_cast<std::uint8_t>(1U << (rng.next() % 8));
        if (rng.next() % 3 == 0) piece.resize(1 + rng.next() % (piece.size() - 1));
        break;
      case 3: {
        // A full block (code 0xFF and 254 data bytes), cut or complete.
        piece.push_back(0xFF);
        const std::size_t data = rng.next() % 2 == 0 ? 254 : rng.next() % 254;
        for (std::size_t k = 0; k < data; ++k) piece.push_back(static_cast<std::uint8_t>(1 + rng.next() % 255));
        if (rng.next() % 2 == 0) piece.push_back(static_cast<std::uint8_t>(1 + rng.next() % 4));
        piece.push_back(0);
        break;
      }
      case 4: {
        // Longer than any frame: a valid COBS run of 240 to 600 bytes.
        const std::size_t n = 240 + rng.next() % 360;
        for (std::size_t k = 0; k < n; ++k) {
          piece.push_back(k % 200 == 0 ? static_cast<std::uint8_t>(1 + rng.next() % 8) : static_cast<std::uint8_t>(1 + rng.next() % 255));
        }
        piece.push_back(0);
        break;
      }
      case 5: {
        const std::size_t n = rng.next() % 40;
        for (std::size_t k = 0; k < n; ++k) piece.push_back(static_cast<std::uint8_t>(rng.next() % 4 == 0 ? 0 : rng.next()));
        break;
      }
      case 6:
        piece = {0, 0};
        break;
      default:
        vf_test::append_frame(piece, command(CommandCode::Stop), static_cast<std::uint16_t>(i));
        break;
    }
    stream.insert(stream.end(), piece.begin(), piece.end());
  }
  stream.push_back(0);
  ReferenceDecoder reference;
  for (const std::uint8_t b : stream) reference.push(b);
  const DecoderCounters& r = reference.counters;
  CHECK_TRUE(r.frames_ok > 500 && r.cobs_errors > 50 && r.length_errors > 200 && r.crc_errors > 50);
  CHECK_TRUE(r.version_errors > 10 && r.unknown_id_errors > 10);
  for (int trial = 0; trial < 10; ++trial) {
    FrameDecoder d;
    std::vector<vf_test::DecodedFrame> got;
    std::size_t at = 0;
    while (at < stream.size()) {
      std::size_t chunk = trial == 0 ? 1 : 1 + rng.next() % 600;
      if (chunk > stream.size() - at) chunk = stream.size() - at;
      bool done = false;
      at += d.push(stream.data() + at, chunk, done);
      if (done) got.push_back({d.frame().id, d.frame().sequence, Bytes(d.frame().payload, d.frame().payload + d.frame().payload_size)});
    }
    CHECK_EQUAL(reference.frames.size(), got.size());
    for (std::size_t k = 0; k < got.size() && k < reference.frames.size(); ++k) {
      CHECK_EQUAL(reference.frames[k].id, got[k].id);
      CHECK_EQUAL(reference.frames[k].sequence, got[k].sequence);
      CHECK_TRUE(reference.frames[k].payload == got[k].payload);
    }
    const DecoderCounters& c = d.counters();
    CHECK_EQUAL(r.frames_ok, c.frames_ok);
    CHECK_EQUAL(r.cobs_errors, c.cobs_errors);
    CHECK_EQUAL(r.length_errors, c.length_errors);
    CHECK_EQUAL(r.crc_errors, c.crc_errors);
    CHECK_EQUAL(r.version_errors, c.version_errors);
    CHECK_EQUAL(r.unknown_id_errors, c.unknown_id_errors);
  }
}

// A frame encoded a slice at a time into a ring is byte for byte the frame
// encode_frame builds, whatever the slice size, the payload (zeros, 0xFF,
// random; empty to the largest) and where in the ring it starts and wraps.
TEST(Protocol, testThatTheStreamEncoderWritesTheBytesOfEncodeFrame) {
  vf_test::Rng rng(47);
  constexpr std::size_t kRing = 512;
  std::uint8_t ring[kRing] = {};
  FrameStreamEncoder stream(ring, kRing);
  for (int trial = 0; trial < 600; ++trial) {
    const std::size_t size = trial % 3 == 0 ? kMaxPayload - trial % 7 : rng.next() % (kMaxPayload + 1);
    Bytes payload(size);
    for (auto& b : payload) {
      switch (trial % 4) {
        case 0: b = 0; break;
        case 1: b = 0xFF; break;
        default: b = static_cast<std::uint8_t>(rng.next() % 3 == 0 ? 0 : rng.next()); break;
      }
    }
    const auto sequence = static_cast<std::uint16_t>(rng.next());
    std::uint8_t whole[kMaxWireFrame];
    const std::size_t n = encode_frame(0x20, sequence, payload.data(), size, whole, sizeof whole);
    CHECK_TRUE(n > 0);
    const std::size_t start = rng.next() % kRing;
    CHECK_TRUE(stream.stage(0x20, sequence, payload.data(), size, start));
    CHECK_EQUAL(n, stream.wire_size());
    CHECK_FALSE(stream.stage(0x20, sequence, payload.data(), size, start));  // one frame at a time
    const std::size_t budget = 1 + rng.next() % 64;
    std::size_t slices = 1;
    while (!stream.encode_some(budget)) ++slices;
    CHECK_EQUAL((size + kHeaderSize + kCrcSize + budget - 1) / budget, slices);
    CHECK_FALSE(stream.busy());
    for (std::size_t i = 0; i < n; ++i) CHECK_EQUAL(whole[i], ring[(start + i) % kRing]);
  }
}

TEST(Protocol, testThatDecoderResynchronisesAfterAFrameCutShort) {
  const Bytes a = vf_test::frame_of(command(CommandCode::Start), 1);
  const Bytes b = vf_test::frame_of(command(CommandCode::Stop), 2);
  const Bytes c = vf_test::frame_of(command(CommandCode::Tare), 3);
  {
    // Cut, then a delimiter: the cut frame is counted, the next one arrives.
    Bytes s(a.begin(), a.begin() + 3);
    s.push_back(0);
    s.insert(s.end(), b.begin(), b.end());
    FrameDecoder d;
    const auto frames = vf_test::decode_all(d, s);
    CHECK_EQUAL(1U, frames.size());
    CHECK_EQUAL(2U, frames[0].sequence);
    CHECK_EQUAL(1U, d.counters().dropped());
  }
  {
    // Cut and run straight into the next frame: those two merge and are
    // lost together (counted once); the frame after them arrives.
    Bytes s(a.begin(), a.begin() + 5);
    s.insert(s.end(), b.begin(), b.end());
    s.insert(s.end(), c.begin(), c.end());
    FrameDecoder d;
    const auto frames = vf_test::decode_all(d, s);
    CHECK_EQUAL(1U, frames.size());
    CHECK_EQUAL(3U, frames[0].sequence);
    CHECK_EQUAL(1U, d.counters().dropped());
  }
}

TEST(Protocol, testThatAnOverlongFrameIsDroppedWithoutStalling) {
  // Well-formed COBS of 600 bytes: too long for any frame.
  const Bytes raw(600, 0x55);
  Bytes s(cobs_max_encoded_size(raw.size()));
  s.resize(cobs_encode(raw.data(), raw.size(), s.data(), s.size()));
  s.push_back(0);
  // And noise that never completes a COBS block.
  s.insert(s.end(), 5000, 0x55);
  s.push_back(0);
  const Bytes good = vf_test::frame_of(command(CommandCode::Start), 9);
  s.insert(s.end(), good.begin(), good.end());
  FrameDecoder d;
  const auto frames = vf_test::decode_all(d, s);
  CHECK_EQUAL(1U, frames.size());
  CHECK_EQUAL(1U, d.counters().length_errors);
  CHECK_EQUAL(1U, d.counters().cobs_errors);
}

TEST(Protocol, testThatRandomBytesNeverCrashOrYieldInvalidFrames) {
  vf_test::Rng rng(13);
  FrameDecoder d;
  std::size_t frames = 0;
  for (int i = 0; i < 200000; ++i) {
    // Mostly non-zero bytes so that long frames and overflows occur.
    const std::uint64_t r = rng.next();
    const auto byte = static_cast<std::uint8_t>((r & 0x3F) == 0 ? 0 : (r >> 8));
    if (d.push(byte)) {
      ++frames;
      CHECK_TRUE(payload_size_allowed(d.frame().id, d.frame().payload_size));
    }
  }
  CHECK_TRUE(d.counters().dropped() > 1000);
  CHECK_TRUE(frames < 5);
}

TEST(Protocol, testThatSequenceCountersWorkAcrossTheWrap) {
  SequenceTracker t;
  CHECK_TRUE(t.observe(65533) == SequenceEvent::First);
  CHECK_TRUE(t.observe(65534) == SequenceEvent::InOrder);
  CHECK_TRUE(t.observe(65535) == SequenceEvent::InOrder);
  CHECK_TRUE(t.observe(0) == SequenceEvent::InOrder);   // the wrap is in order
  CHECK_TRUE(t.observe(0) == SequenceEvent::Duplicate);
  CHECK_TRUE(t.observe(65535) == SequenceEvent::Reordered);
  CHECK_TRUE(t.observe(1) == SequenceEvent::InOrder);
  CHECK_EQUAL(0U, t.counters().lost);
  // A gap across the wrap: 65534 -> 2 loses 65535, 0, 1.
  SequenceTracker g;
  (void)g.observe(65534);
  CHECK_TRUE(g.observe(2) == SequenceEvent::Gap);
  CHECK_EQUAL(3U, g.counters().lost);
  CHECK_EQUAL(1U, g.counters().gaps);
  // A long in-order run through several wraps: nothing lost.
  SequenceTracker r;
  std::uint16_t s = 100;
  for (int i = 0; i < 200000; ++i) (void)r.observe(s++);
  CHECK_EQUAL(200000U, r.counters().received);
  CHECK_EQUAL(0U, r.counters().lost + r.counters().duplicates + r.counters().reordered);
}

TEST(Protocol, testThatMessageEncoderNumbersFramesAndWraps) {
  MessageEncoder e;
  e.set_next_sequence(65535);
  std::uint8_t wire[kMaxWireFrame];
  FrameDecoder d;
  std::size_t n = e.encode(command(CommandCode::Stop), wire, sizeof wire);
  auto f = vf_test::decode_all(d, wire, n);
  CHECK_EQUAL(65535U, f.at(0).sequence);
  n = e.encode(command(CommandCode::Stop), wire, sizeof wire);
  f = vf_test::decode_all(d, wire, n);
  CHECK_EQUAL(0U, f.at(0).sequence);
  // Too small a buffer: nothing written, the number is not used up.
  CHECK_EQUAL(0U, e.encode(command(CommandCode::Stop), wire, 4));
  CHECK_EQUAL(1U, e.next_sequence());
}

TEST(Protocol, testThatSaturatingCountersStopAtTheirMaximum) {
  Bytes bad = raw_wire(kProtocolVersion, 0x10, 1, {1}, true);
  FrameDecoder d;
  for (int i = 0; i < 3; ++i) (void)vf_test::decode_all(d, bad);
  CHECK_EQUAL(3U, d.counters().crc_errors);
  std::uint32_t c = 0xFFFFFFFEU;
  vf::saturating_add(c, 5);
  CHECK_EQUAL(0xFFFFFFFFU, c);
}

TEST(Protocol, testThatDocWorkedExamplesDecode) {
  std::ifstream in(VF_SOURCE_DIR "/docs/protocol.md");
  CHECK_TRUE_TEXT(in.good(), "docs/protocol.md not found");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();

  const Bytes start = hex_block_after(doc, "<!-- worked-example: command-start -->");
  CHECK_TRUE(vf_test::frame_of(command(CommandCode::Start), 1) == start);
  FrameDecoder d;
  auto frames = vf_test::decode_all(d, start);
  CHECK_EQUAL(1U, frames.size());
  Command c;
  CHECK_TRUE(vf_test::payload_as(frames[0], c));
  CHECK_EQUAL(1U, frames[0].sequence);
  CHECK_EQUAL(static_cast<unsigned>(CommandCode::Start), c.command);

  const Bytes tm_wire = hex_block_after(doc, "<!-- worked-example: tracker-measurement -->");
  frames = vf_test::decode_all(d, tm_wire);
  CHECK_EQUAL(1U, frames.size());
  CHECK_EQUAL(0x0102U, frames[0].sequence);
  TrackerMeasurement tm;
  CHECK_TRUE(vf_test::payload_as(frames[0], tm));
  CHECK_EQUAL(7U, tm.sequence);
  CHECK_EQUAL(1000000U, tm.capture_time_us);
  CHECK_EQUAL(0U, tm.frame);
  CHECK_EQUAL(kHasHalfWidth, tm.flags);
  CHECK_EQUAL(0.01F, tm.point[0]);
  CHECK_EQUAL(0.02F, tm.point[1]);
  CHECK_EQUAL(1.0F, tm.tangent[0]);
  CHECK_EQUAL(0.0017F, tm.half_width);
  CHECK_TRUE(vf_test::frame_of(tm, 0x0102) == tm_wire);
  CHECK_EQUAL(0U, d.counters().dropped());
}

TEST(Protocol, testThatDocMessageTableMatchesTheCode) {
  std::ifstream in(VF_SOURCE_DIR "/docs/protocol.md");
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    // Rows like "| 0x20 | Telemetry | robot -> host | 132 |".
    if (line.rfind("| 0x", 0) != 0) continue;
    std::istringstream cells(line);
    std::string cell[5];
    for (std::string& c : cell) {
      std::getline(cells, c, '|');
      c.erase(0, c.find_first_not_of(' '));
      c.erase(c.find_last_not_of(' ') + 1);
    }
    const auto id = static_cast<std::uint8_t>(std::stoul(cell[1], nullptr, 16));
    STRCMP_EQUAL(message_name(id), cell[2].c_str());
    ++rows;
    if (cell[4].find_first_not_of("0123456789") != std::string::npos) continue;  // variable length
    const std::size_t size = std::stoul(cell[4]);
    CHECK_TRUE_TEXT(payload_size_allowed(id, size), line.c_str());
    CHECK_FALSE(payload_size_allowed(id, size + 1));
    CHECK_FALSE(payload_size_allowed(id, size - 1));
  }
  CHECK_EQUAL(15, rows);
}
