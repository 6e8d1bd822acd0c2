#pragma once
// The host side of the runtime: decodes what arrives on the host serial port,
// turns each wire message into a request of the controller's
// (vf/link/wire_requests.hpp: commands, parameters, tracker measurements,
// camera calibration; a task's parts through the TaskLoader), answers with
// Ack/Nack, and sends the decimated Telemetry and a FaultReport for every
// newly latched fault. No wire type goes below it.
// Bounded work per tick: at most kMaxBytesPerPoll bytes are read and
// decoded (a run of bytes at a time), and frames go out through a fixed ring
// queue (a frame that does not fit is dropped whole, never sent in part).
// A tracker measurement is decoded on the tick its frame completes and
// handed to the controller (Controller::measurement, with the time it was
// received) at the start of the next tick's poll(), so that the two costs
// fall on different ticks; the law uses it from that tick on. A frame that
// completes behind it in the same poll() hands it over first, so frames are
// still handled in the order they arrived and none waits more than a tick.
// A refused measurement is answered with a Nack on the tick it is handed
// over.
// Telemetry is the one large frame, and no tick pays for all of it: its tick
// takes the snapshot (and the frame's sequence number and queue room), the
// next serialises it, and each tick after CRCs and COBS-encodes at most
// kTelemetryBytesPerTick of its bytes (kTelemetryLatencyTicks); a tick that
// handled a received frame, or handed a measurement over, skips its share.
// The port is offered only complete frames; one queued behind the telemetry
// frame being built waits for it, so frames go out in the order of their
// sequence numbers.
// A request (Command, ParamSet, TaskUpload, CameraCalibration) that arrives
// again with the id, sequence and payload of the last one answered is a
// resend of it: it gets that answer again and is not applied a second time.
#include "vf/hal/serial_port.hpp"
#include "vf/protocol/frame.hpp"
#include "vf/protocol/messages.hpp"
#include "vf/link/task_loader.hpp"
#include "vf/runtime/controller.hpp"

namespace vf::runtime {

struct LinkCounters {
  std::uint32_t overruns = 0;       // the port reported lost bytes
  std::uint32_t tx_dropped = 0;     // frames that did not fit the queue
  std::uint32_t nacks_sent = 0;
  std::uint32_t telemetry_sent = 0;
  std::uint32_t repeats_answered = 0;  // resent requests answered again, not applied again
};

protocol::Telemetry make_telemetry(const StateRecord& s, std::uint32_t frames_dropped);

class HostLink {
 public:
  static constexpr std::size_t kMaxBytesPerPoll = 512;
  static constexpr std::size_t kTxQueueBytes = 2048;
  static_assert((kTxQueueBytes & (kTxQueueBytes - 1)) == 0, "the queue is a ring of 2^k bytes");
  // The telemetry frame's bytes (138) CRC'd and COBS-encoded per tick.
  static constexpr std::size_t kTelemetryBytesPerTick = 48;
  // A telemetry frame is complete on the wire at the end of the tick this
  // many after its snapshot's (one to serialise, three slices), one more for
  // each tick between that handled a received frame or handed a tracker
  // measurement over, and at the latest at the next snapshot. With
  // telemetry_decimation 1 all of it happens on its own tick; with a
  // decimation below kTelemetryLatencyTicks + 1, the frame before is
  // completed at the next snapshot.
  static constexpr std::size_t kTelemetryLatencyTicks =
      1 + (protocol::kTelemetryWireSize - 2 + kTelemetryBytesPerTick - 1) / kTelemetryBytesPerTick;

  // The task loader writes the path buffer the controller follows.
  HostLink(Controller& controller, Path& path)
      : controller_(controller), loader_(path, controller.task_upload_storage()), telemetry_(queue_, kTxQueueBytes) {}
  HostLink(const HostLink&) = delete;
  HostLink& operator=(const HostLink&) = delete;

  // Before the tick: hands over the tracker measurement received at the last
  // tick, then reads and handles what arrived.
  void poll(hal::SerialPort& port, std::uint64_t now_us);
  // Hands a tracker measurement that poll() received to the controller now
  // (poll() does at its start; a reconfiguration does before it applies).
  void hand_over_measurement();
  // After the tick: queues telemetry and fault reports, and writes what the
  // port takes.
  void publish(hal::SerialPort& port);

  const protocol::DecoderCounters& decoder_counters() const { return decoder_.counters(); }
  const protocol::SequenceCounters& sequence_counters() const { return rx_sequence_.counters(); }
  const LinkCounters& counters() const { return counters_; }
  const TaskLoader& loader() const { return loader_; }
  // Drops a task upload in progress (a reconfiguration overwrites the
  // storage its segments are written to).
  void abandon_task_upload() { loader_.abandon(); }

  // One decoded request, handled as if its frame had arrived (what poll()
  // does for each request frame; for the simulator and tests that speak the
  // wire's types without its framing). A TrackerMeasurement given here goes
  // to the controller at once.
  Reply handle(const protocol::Command& m);
  Reply handle(const protocol::ParamSet& m);
  Reply handle(const protocol::TaskUpload& m);
  Reply handle(const protocol::CameraCalibration& m);
  Reply handle(const protocol::TrackerMeasurement& m, std::uint64_t now_us);

 private:
  void dispatch(const protocol::FrameView& frame, std::uint64_t now_us);
  void reply(std::uint8_t id, std::uint16_t sequence, const Reply& r);
  // The Controller's answer to a request frame (decoded and applied).
  Reply apply_request(const protocol::FrameView& frame);

  // The last request answered, to recognise a resend of it.
  struct AnsweredRequest {
    bool valid = false;
    std::uint8_t id = 0;
    std::uint16_t sequence = 0;
    std::size_t payload_size = 0;
    std::uint16_t payload_crc = 0;
    Reply reply;
  };
  template <class M>
  void send(const M& m);
  void snapshot_telemetry();
  // One tick's share of the telemetry frame in progress (all of what is
  // left with `complete`).
  void build_telemetry(bool complete);
  void flush(hal::SerialPort& port);
  std::size_t queued() const { return tail_ - head_; }
  // The end of what the port may take: everything queued, or up to the
  // telemetry frame being encoded.
  std::size_t sendable_end() const { return telemetry_state_ == TelemetryState::Idle ? tail_ : telemetry_start_; }

  Controller& controller_;
  TaskLoader loader_;
  protocol::FrameDecoder decoder_;
  protocol::SequenceTracker rx_sequence_;
  protocol::MessageEncoder encoder_;
  // The ring: [head_, tail_) queued, positions counted from the start and
  // taken modulo kTxQueueBytes (which divides 2^32 and 2^64).
  std::uint8_t queue_[kTxQueueBytes] = {};
  std::size_t head_ = 0;
  std::size_t tail_ = 0;
  // The telemetry frame in progress: snapped (its record, sequence number
  // and queue room taken), then staged in the stream encoder.
  enum class TelemetryState : std::uint8_t { Idle, Snapped, Staged };
  TelemetryState telemetry_state_ = TelemetryState::Idle;
  protocol::Telemetry telemetry_snapshot_;
  std::uint16_t telemetry_sequence_ = 0;
  std::size_t telemetry_start_ = 0;  // its queue position
  protocol::FrameStreamEncoder telemetry_;
  // The tracker measurement poll() received, until it is handed over, with
  // its frame's id and sequence for a refusal's Nack.
  struct PendingMeasurement {
    bool valid = false;
    VisionSample sample;
    std::uint64_t received_us = 0;
    std::uint8_t id = 0;
    std::uint16_t sequence = 0;
  };
  PendingMeasurement pending_measurement_;
  // poll() handled a received frame, or handed over a measurement, this tick.
  bool handled_frame_ = false;
  std::uint32_t decimation_count_ = 0;
  AnsweredRequest last_request_;
  LinkCounters counters_;
};

}  // namespace vf::runtime
