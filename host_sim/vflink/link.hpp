#pragma once
// vflink's host library: sends and receives vfcore protocol frames over a
// pty, a UNIX or TCP socket, or a tty in raw mode (vf::board::host::open_link),
// with the protocol's one implementation (vf/protocol).
#include "vf/protocol/messages.hpp"

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace vflink {

struct Frame {
  std::uint8_t id = 0;
  std::uint16_t sequence = 0;
  std::vector<std::uint8_t> payload;

  template <class M>
  bool as(M& m) const {
    return id == static_cast<std::uint8_t>(M::kId) &&
           vf::protocol::decode_payload(payload.data(), payload.size(), m);
  }
};

// The answer to a request: Ack, Nack (with reason and detail) or no answer.
struct Answer {
  enum class Kind { Ack, Nack, Timeout, LinkDown } kind = Kind::Timeout;
  vf::protocol::Nack nack;
  bool ok() const { return kind == Kind::Ack; }
  std::string text() const;
};

class Link {
 public:
  Link() = default;
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  // Opens a device (see vf/board/host/link_device.hpp); false with error().
  bool open(const std::string& spec, int baud);
  // Uses an already open descriptor (made non-blocking); the link owns it.
  void adopt(int fd);
  const std::string& error() const { return error_; }
  // The pty slave to open, when the link is a new pty.
  const std::string& peer() const { return peer_; }
  bool up() const { return fd_ >= 0 && !down_; }

  // Sends one frame, waiting for the device to take all of it.
  template <class M>
  bool send(const M& m) {
    std::uint8_t wire[vf::protocol::kMaxWireFrame];
    const std::size_t n = encoder_.encode(m, wire, sizeof wire);
    return n != 0 && write_all(wire, n);
  }
  // Sends m and waits up to timeout_ms for the Ack or Nack that answers it
  // (matched by acked id and sequence), sending the same frame again, with
  // the same sequence, up to resends() more times when no answer comes. What
  // had already arrived before the request is read first (to `others`), so a
  // backlog of buffered telemetry neither delays the answer nor passes for
  // it. The firmware answers a resend of its last request with the same
  // answer and does not apply it again (vf::runtime::HostLink), so a command
  // whose answer was lost is reported as applied, once. Frames that arrive
  // meanwhile go to `others` (if given).
  template <class M>
  Answer request(const M& m, int timeout_ms, std::vector<Frame>* others = nullptr) {
    std::uint8_t wire[vf::protocol::kMaxWireFrame];
    const std::uint16_t seq = encoder_.next_sequence();
    const std::size_t n = encoder_.encode(m, wire, sizeof wire);
    if (n == 0) return down_answer();
    drain(others);
    Answer a;
    for (int attempt = 0; attempt <= resends_; ++attempt) {
      if (!write_all(wire, n)) return down_answer();
      a = wait_answer(static_cast<std::uint8_t>(M::kId), seq, timeout_ms, others);
      if (a.kind != Answer::Kind::Timeout) return a;
      ++resent_;
    }
    return a;
  }
  // Reads and hands to `others` (or drops) everything that has arrived.
  void drain(std::vector<Frame>* others);
  // The sequence number of the next frame sent.
  std::uint16_t next_sequence() const { return encoder_.next_sequence(); }
  void set_next_sequence(std::uint16_t s) { encoder_.set_next_sequence(s); }
  // How many times request() sends a frame again (0 by default).
  void set_resends(int n) { resends_ = n < 0 ? 0 : n; }
  int resends() const { return resends_; }
  // Requests sent again because no answer came in time.
  std::uint32_t resent() const { return resent_; }
  // Frames received within timeout_ms (returns as soon as one batch arrived;
  // an empty result means the time ran out).
  std::vector<Frame> receive(int timeout_ms);

  const vf::protocol::DecoderCounters& counters() const { return decoder_.counters(); }
  const vf::protocol::SequenceCounters& sequence_counters() const { return sequence_.counters(); }

 private:
  bool write_all(const std::uint8_t* data, std::size_t size);
  Answer wait_answer(std::uint8_t id, std::uint16_t seq, int timeout_ms, std::vector<Frame>* others);
  Answer down_answer() const;

  int fd_ = -1;
  int resends_ = 0;
  std::uint32_t resent_ = 0;
  int keep_open_ = -1;
  bool down_ = false;
  std::string error_;
  std::string peer_;
  vf::protocol::FrameDecoder decoder_;
  vf::protocol::MessageEncoder encoder_;
  vf::protocol::SequenceTracker sequence_;
};

// Uploads a task part by part, each waiting for its Ack. Stops at the first
// refusal; `failed_part` then names it (e.g. "segment 0", "vertices 32").
Answer upload_task(Link& link, const vf::protocol::TaskPlan& plan, int timeout_ms,
                   std::string* failed_part);

// What flush_stale() dropped: how many frames, and the span of firmware
// time of the Telemetry among them.
struct Flushed {
  std::size_t frames = 0;
  std::size_t telemetry = 0;
  std::uint64_t oldest_us = 0;
  std::uint64_t newest_us = 0;
  // " (telemetry t=A..B s)", or "" with no Telemetry.
  std::string describe() const;
};
// Reads and drops what the link delivers during the first window_ms after
// the call (and at least what had already arrived): the peer's buffered
// backlog, seconds old when nothing read the link.
Flushed flush_stale(Link& link, int window_ms);

// The age of each Telemetry frame as it is received: the firmware's clock
// now, estimated as the newest time_us received plus the wall time since it
// arrived, minus the frame's own time_us. A backlog of older frames behind a
// newer one shows its true age.
class FrameAge {
 public:
  // "age=0.012s " for a Telemetry frame, "" for any other.
  std::string observe(const Frame& f, std::chrono::steady_clock::time_point received);

 private:
  bool have_ = false;
  std::uint64_t newest_us_ = 0;
  std::chrono::steady_clock::time_point newest_at_{};
};

// One line of text for any frame (Telemetry in full, the others by field).
std::string describe(const Frame& f);

}  // namespace vflink
