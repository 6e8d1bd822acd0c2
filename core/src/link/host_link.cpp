#include "vf/link/host_link.hpp"

#include "vf/link/wire_requests.hpp"

#include "vf/protocol/crc16.hpp"
#include "vf/saturating.hpp"

namespace vf::runtime {
namespace {

using protocol::MessageId;

// Telemetry stays finite whatever the state holds: a non-finite value goes
// out as 0, and the latched non-finite fault (whose FaultReport carries the
// value) says that it happened.
float finite_or_zero(Real v) { return is_finite(v) ? v : 0.0F; }

void put3(float (&out)[3], const Vec3& v) {
  out[0] = finite_or_zero(v.x());
  out[1] = finite_or_zero(v.y());
  out[2] = finite_or_zero(v.z());
}

}  // namespace

protocol::Telemetry make_telemetry(const StateRecord& s, std::uint32_t frames_dropped) {
  protocol::Telemetry t;
  t.tick = s.tick;
  t.time_us = s.time_us;
  t.run_state = static_cast<std::uint8_t>(s.run_state);
  t.mode = static_cast<std::uint8_t>(s.fixture.mode);
  std::uint8_t flags = 0;
  if (s.fixture.clamped) flags |= protocol::kTelemetryClamped;
  if (s.reference.vision_stale) flags |= protocol::kTelemetryVisionStale;
  if (s.servo.saturated != 0) flags |= protocol::kTelemetryDutySaturated;
  if (s.motors_enabled) flags |= protocol::kTelemetryMotorsEnabled;
  if (s.brake) flags |= protocol::kTelemetryBrake;
  if (s.stalled) flags |= protocol::kTelemetryStalled;
  t.flags = flags;
  t.segment_index = s.fixture.task_segment;
  t.faults = s.faults;
  put3(t.x_m, s.sensed.x_m);
  put3(t.v_mps, s.sensed.v_mps);
  put3(t.f_n, s.sensed.f_n);
  put3(t.v_cmd_mps, s.v_command_mps);
  put3(t.error_m, s.fixture.error);
  put3(t.x_d_m, s.servo.x_d_m);
  put3(t.duty, s.duty);
  t.k_f = finite_or_zero(s.fixture.k_f);
  t.c_tau_eff = finite_or_zero(s.fixture.c_tau_eff);
  t.s_hat_m = finite_or_zero(s.fixture.s_hat_m);
  t.vision_sequence = s.reference.vision.sequence;
  t.vision_age_s = finite_or_zero(s.reference.vision_age_s);
  t.frames_dropped = frames_dropped;
  t.path_vertices = s.reference.path_vertices;
  return t;
}

void HostLink::poll(hal::SerialPort& port, std::uint64_t now_us) {
  hand_over_measurement();
  if (port.take_overrun()) saturating_add(counters_.overruns);
  std::uint8_t bytes[kMaxBytesPerPoll];
  const std::size_t read = port.read(bytes, sizeof bytes);
  const std::size_t n = read < sizeof bytes ? read : sizeof bytes;
  // Each pass consumes at least one byte: at most n passes.
  std::size_t i = 0;
  // bound: kMaxBytesPerPoll passes (each consumes at least one byte of the read)
  while (i < n) {
    bool frame_done = false;
    i += decoder_.push(bytes + i, n - i, frame_done);
    if (frame_done) {
      // A measurement received earlier in this poll goes first: in order.
      hand_over_measurement();
      dispatch(decoder_.frame(), now_us);
      handled_frame_ = true;
    }
  }
}

void HostLink::hand_over_measurement() {
  PendingMeasurement& p = pending_measurement_;
  if (!p.valid) return;
  p.valid = false;
  handled_frame_ = true;
  // Measurements stream at the camera rate: only a refusal is answered.
  const Reply r = controller_.measurement(p.sample, p.received_us);
  if (!r.ok) reply(p.id, p.sequence, r);
}

template <class M>
void HostLink::send(const M& m) {
  std::uint8_t frame[protocol::kMaxWireFrame];
  const std::size_t n = encoder_.encode(m, frame, sizeof frame);
  if (n == 0 || n > kTxQueueBytes - queued()) {
    // Dropped whole; a frame that was encoded has used up its sequence
    // number, so that the host sees the loss as a gap.
    saturating_add(counters_.tx_dropped);
    return;
  }
  // Behind whatever is queued, the telemetry frame being encoded included.
  // bound: kMaxWireFrame (the encoded frame)
  for (std::size_t i = 0; i < n; ++i) queue_[(tail_ + i) & (kTxQueueBytes - 1)] = frame[i];
  tail_ += n;
}

void HostLink::snapshot_telemetry() {
  // A frame still in progress (a decimation below kTelemetryLatencyTicks + 1)
  // is completed first.
  if (telemetry_state_ != TelemetryState::Idle) build_telemetry(true);
  if (protocol::kTelemetryWireSize > kTxQueueBytes - queued()) {
    // Dropped whole, its sequence number used up (a gap for the host).
    saturating_add(counters_.tx_dropped);
    (void)encoder_.take_sequence();
    return;
  }
  telemetry_snapshot_ = make_telemetry(controller_.state(), decoder_.counters().dropped());
  telemetry_sequence_ = encoder_.take_sequence();
  telemetry_start_ = tail_;
  tail_ += protocol::kTelemetryWireSize;
  telemetry_state_ = TelemetryState::Snapped;
  saturating_add(counters_.telemetry_sent);
}

void HostLink::build_telemetry(bool complete) {
  if (telemetry_state_ == TelemetryState::Snapped) {
    std::uint8_t payload[protocol::kMaxPayload];
    const std::size_t n = protocol::encode_payload(telemetry_snapshot_, payload);
    (void)telemetry_.stage(static_cast<std::uint8_t>(protocol::MessageId::Telemetry), telemetry_sequence_, payload, n,
                           telemetry_start_);
    telemetry_state_ = TelemetryState::Staged;
    if (!complete) return;
  }
  if (telemetry_state_ == TelemetryState::Staged &&
      telemetry_.encode_some(complete ? protocol::kMaxFrame : kTelemetryBytesPerTick)) {
    telemetry_state_ = TelemetryState::Idle;
  }
}

void HostLink::reply(std::uint8_t id, std::uint16_t sequence, const Reply& r) {
  if (r.ok) {
    protocol::Ack a;
    a.acked_id = id;
    a.acked_sequence = sequence;
    send(a);
    return;
  }
  protocol::Nack nack;
  nack.acked_id = id;
  nack.acked_sequence = sequence;
  nack.reason = static_cast<std::uint8_t>(nack_reason(r.reason));
  nack.detail = r.detail;
  saturating_add(counters_.nacks_sent);
  send(nack);
}

Reply HostLink::apply_request(const protocol::FrameView& frame) {
  const Reply malformed = Reply::nack(Refusal::Malformed);
  switch (static_cast<MessageId>(frame.id)) {
    case MessageId::Command: {
      protocol::Command m;
      return protocol::decode_message(frame, m) ? handle(m) : malformed;
    }
    case MessageId::ParamSet: {
      protocol::ParamSet m;
      return protocol::decode_message(frame, m) ? handle(m) : malformed;
    }
    case MessageId::TaskUpload: {
      protocol::TaskUpload m;
      return protocol::decode_message(frame, m) ? handle(m) : malformed;
    }
    case MessageId::CameraCalibration: {
      protocol::CameraCalibration m;
      return protocol::decode_message(frame, m) ? handle(m) : malformed;
    }
    default: break;
  }
  return Reply::nack(Refusal::NotAccepted, frame.id);
}

Reply HostLink::handle(const protocol::Command& m) {
  RunCommand c = RunCommand::Stop;
  if (!command_from_wire(m.command, c)) return Reply::nack(Refusal::UnknownCommand, m.command);
  return controller_.command(c);
}

Reply HostLink::handle(const protocol::ParamSet& m) {
  return controller_.set_params(params_from_wire(m, controller_.faults()));
}

Reply HostLink::handle(const protocol::CameraCalibration& m) {
  if (controller_.state().run_state == RunState::Running) return Reply::nack(Refusal::Busy);
  CameraCalibration c;
  if (!camera_from_wire(m, controller_.faults(), c)) return Reply::nack(Refusal::OutOfRange);
  return controller_.camera(c);
}

Reply HostLink::handle(const protocol::TrackerMeasurement& m, std::uint64_t now_us) {
  return controller_.measurement(sample_from_wire(m), now_us);
}

Reply HostLink::handle(const protocol::TaskUpload& m) {
  if (controller_.busy()) return Reply::nack(Refusal::Busy);
  // A value too large to compute with (or not finite) latches a fault. The
  // loader still reads the part, so that the Nack names the field; a part
  // the loader would take is refused all the same, and the upload abandoned.
  ParamKey bad_key = ParamKey::Segment;
  const bool computable = check_task_values(m, controller_.faults(), &bad_key);
  const bool begin = m.part == static_cast<std::uint8_t>(protocol::TaskPart::Begin);
  const bool commit = m.part == static_cast<std::uint8_t>(protocol::TaskPart::Commit);
  FixtureConfig committed;  // the loader's Commit writes it
  Reply r = loader_.handle(m, controller_.fixture_period_s(), committed);
  if (begin) (void)controller_.begin_task();
  if (!computable && r.ok) {
    loader_.abandon();
    const bool vertices = m.part == static_cast<std::uint8_t>(protocol::TaskPart::Vertices);
    const int segment = m.part == static_cast<std::uint8_t>(protocol::TaskPart::Segment) ? m.segment.index : -1;
    r = vertices ? Reply::nack(Refusal::TaskInvalid, m.first_vertex)
                 : Reply::nack(Refusal::FieldInvalid, field_detail(segment, bad_key));
  }
  if (!computable) return r;
  if (commit && r.ok) return controller_.commit_task(committed);
  return r;
}

void HostLink::dispatch(const protocol::FrameView& frame, std::uint64_t now_us) {
  (void)rx_sequence_.observe(frame.sequence);
  switch (static_cast<MessageId>(frame.id)) {
    case MessageId::Command:
    case MessageId::ParamSet:
    case MessageId::TaskUpload:
    case MessageId::CameraCalibration: {
      const std::uint16_t crc = protocol::crc16(frame.payload, frame.payload_size);
      AnsweredRequest& last = last_request_;
      if (last.valid && last.id == frame.id && last.sequence == frame.sequence &&
          last.payload_size == frame.payload_size && last.payload_crc == crc) {
        saturating_add(counters_.repeats_answered);
        reply(frame.id, frame.sequence, last.reply);
        return;
      }
      const Reply r = apply_request(frame);
      last = AnsweredRequest{true, frame.id, frame.sequence, frame.payload_size, crc, r};
      reply(frame.id, frame.sequence, r);
      return;
    }
    case MessageId::TrackerMeasurement: {
      // Decoded now, handed to the controller at the next tick
      // (hand_over_measurement).
      protocol::TrackerMeasurement m;
      if (!protocol::decode_message(frame, m)) {
        reply(frame.id, frame.sequence, Reply::nack(Refusal::Malformed));
        return;
      }
      pending_measurement_ = PendingMeasurement{true, sample_from_wire(m), now_us, frame.id, frame.sequence};
      return;
    }
    case MessageId::Ack:
    case MessageId::Nack:
    case MessageId::Telemetry:
    case MessageId::FaultReport:
    case MessageId::HilActuation:
    case MessageId::HilSensing:
    case MessageId::HilConfigImage:
    case MessageId::HilPath:
    case MessageId::HilStart:
    case MessageId::HilReady:
      break;
  }
  reply(frame.id, frame.sequence, Reply::nack(Refusal::NotAccepted, frame.id));
}

void HostLink::publish(hal::SerialPort& port) {
  const StateRecord& s = controller_.state();
  for (std::size_t bit = 0; s.new_faults != 0 && bit < kFaultBitCount; ++bit) {
    if ((s.new_faults & (1U << bit)) == 0) continue;
    const safety::FaultRecord& r = controller_.faults().record(bit);
    protocol::FaultReport f;
    f.tick = r.tick;
    f.code = static_cast<std::uint16_t>(bit);
    f.axis = r.axis;
    f.value = r.value;
    f.latched = s.faults;
    send(f);
  }
  const std::uint16_t decimation = controller_.config().telemetry_decimation;
  if (++decimation_count_ >= decimation) {
    decimation_count_ = 0;
    snapshot_telemetry();
    // Every tick's frame is all of that tick's telemetry work anyway.
    if (decimation <= 1 && telemetry_state_ != TelemetryState::Idle) build_telemetry(true);
  } else if (telemetry_state_ != TelemetryState::Idle && !handled_frame_) {
    // A tick that handled a received frame has done its share of the link's
    // work: the telemetry frame waits a tick.
    build_telemetry(false);
  }
  handled_frame_ = false;
  flush(port);
}

void HostLink::flush(hal::SerialPort& port) {
  // At most two writes: up to the ring's end, then from its start.
  for (int part = 0; part < 2; ++part) {
    const std::size_t pending = sendable_end() - head_;
    if (pending == 0) return;
    const std::size_t at = head_ & (kTxQueueBytes - 1);
    const std::size_t contiguous = pending < kTxQueueBytes - at ? pending : kTxQueueBytes - at;
    const std::size_t n = port.write(queue_ + at, contiguous);
    const std::size_t sent = n < contiguous ? n : contiguous;
    head_ += sent;
    if (sent < contiguous) return;
  }
}

}  // namespace vf::runtime
