#pragma once
// vflink's host library: sends and receives vfcore protocol frames over a
// pty, a UNIX or TCP socket, or a tty in raw mode (vf::board::host::open_link),
// with the protocol's one implementation (vf/protocol).
#include "vf/protocol/messages.hpp"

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
  // Sends m and waits up to timeout_ms for the Ack or Nack that answers it.
  // Frames that arrive meanwhile go to `others` (if given).
  template <class M>
  Answer request(const M& m, int timeout_ms, std::vector<Frame>* others = nullptr) {
    const std::uint16_t seq = encoder_.next_sequence();
    if (!send(m)) return down_answer();
    return wait_answer(static_cast<std::uint8_t>(M::kId), seq, timeout_ms, others);
  }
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

// One line of text for any frame (Telemetry in full, the others by field).
std::string describe(const Frame& f);

}  // namespace vflink
