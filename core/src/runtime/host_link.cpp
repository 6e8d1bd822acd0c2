#include "vf/runtime/host_link.hpp"

#include "vf/protocol/crc16.hpp"
#include "vf/protocol/saturating.hpp"

namespace vf::runtime {
namespace {

using protocol::MessageId;
using protocol::NackReason;
using protocol::saturating_add;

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
  if (s.vision_stale) flags |= protocol::kTelemetryVisionStale;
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
  put3(t.v_cmd_mps, s.fixture.v);
  put3(t.error_m, s.fixture.error);
  put3(t.x_d_m, s.servo.x_d_m);
  put3(t.duty, s.duty);
  t.k_f = finite_or_zero(s.fixture.k_f);
  t.c_tau_eff = finite_or_zero(s.fixture.c_tau_eff);
  t.s_hat_m = finite_or_zero(s.fixture.s_hat_m);
  t.vision_sequence = s.vision.sequence;
  t.vision_age_s = finite_or_zero(s.vision_age_s);
  t.frames_dropped = frames_dropped;
  t.path_vertices = s.path_vertices;
  return t;
}

void HostLink::poll(hal::SerialPort& port, std::uint64_t now_us) {
  if (port.take_overrun()) saturating_add(counters_.overruns);
  std::uint8_t bytes[kMaxBytesPerPoll];
  const std::size_t n = port.read(bytes, sizeof bytes);
  for (std::size_t i = 0; i < n && i < sizeof bytes; ++i) {
    if (decoder_.push(bytes[i])) dispatch(decoder_.frame(), now_us);
  }
}

template <class M>
void HostLink::send(const M& m) {
  const std::size_t room = kTxQueueBytes - queue_size_;
  if (room < protocol::kMaxWireFrame) {
    // Dropped whole, and its sequence number used up, so that the host sees
    // the loss as a gap.
    saturating_add(counters_.tx_dropped);
    encoder_.set_next_sequence(static_cast<std::uint16_t>(encoder_.next_sequence() + 1U));
    return;
  }
  const std::size_t n = encoder_.encode(m, queue_ + queue_size_, room);
  if (n == 0) {
    saturating_add(counters_.tx_dropped);
    return;
  }
  queue_size_ += n;
}

void HostLink::reply(const protocol::FrameView& frame, const Reply& r) {
  if (r.ok) {
    protocol::Ack a;
    a.acked_id = frame.id;
    a.acked_sequence = frame.sequence;
    send(a);
    return;
  }
  protocol::Nack nack;
  nack.acked_id = frame.id;
  nack.acked_sequence = frame.sequence;
  nack.reason = static_cast<std::uint8_t>(r.reason);
  nack.detail = r.detail;
  saturating_add(counters_.nacks_sent);
  send(nack);
}

Reply HostLink::apply_request(const protocol::FrameView& frame) {
  const Reply malformed = Reply::nack(NackReason::Malformed);
  switch (static_cast<MessageId>(frame.id)) {
    case MessageId::Command: {
      protocol::Command m;
      return protocol::decode_message(frame, m) ? controller_.command(m.command) : malformed;
    }
    case MessageId::ParamSet: {
      protocol::ParamSet m;
      return protocol::decode_message(frame, m) ? controller_.set_params(m) : malformed;
    }
    case MessageId::TaskUpload: {
      protocol::TaskUpload m;
      return protocol::decode_message(frame, m) ? controller_.task(m) : malformed;
    }
    case MessageId::CameraCalibration: {
      protocol::CameraCalibration m;
      return protocol::decode_message(frame, m) ? controller_.camera(m) : malformed;
    }
    default: break;
  }
  return Reply::nack(NackReason::NotAccepted, frame.id);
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
        reply(frame, last.reply);
        return;
      }
      const Reply r = apply_request(frame);
      last = AnsweredRequest{true, frame.id, frame.sequence, frame.payload_size, crc, r};
      reply(frame, r);
      return;
    }
    case MessageId::TrackerMeasurement: {
      // Measurements stream at the camera rate: only a refusal is answered.
      protocol::TrackerMeasurement m;
      const Reply r = protocol::decode_message(frame, m) ? controller_.measurement(m, now_us)
                                                         : Reply::nack(NackReason::Malformed);
      if (!r.ok) reply(frame, r);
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
  reply(frame, Reply::nack(NackReason::NotAccepted, frame.id));
}

void HostLink::publish(hal::SerialPort& port) {
  const StateRecord& s = controller_.state();
  for (std::size_t bit = 0; bit < kFaultBitCount; ++bit) {
    if ((s.new_faults & (1U << bit)) == 0) continue;
    const safety::FaultRecord& r = controller_.supervisor().record(bit);
    protocol::FaultReport f;
    f.tick = r.tick;
    f.code = static_cast<std::uint16_t>(bit);
    f.axis = r.axis;
    f.value = r.value;
    f.latched = s.faults;
    send(f);
  }
  if (++decimation_count_ >= controller_.config().telemetry_decimation) {
    decimation_count_ = 0;
    send(make_telemetry(s, decoder_.counters().dropped()));
    saturating_add(counters_.telemetry_sent);
  }
  flush(port);
}

void HostLink::flush(hal::SerialPort& port) {
  if (queue_size_ == 0) return;
  const std::size_t n = port.write(queue_, queue_size_);
  const std::size_t sent = n < queue_size_ ? n : queue_size_;
  for (std::size_t i = sent; i < queue_size_; ++i) queue_[i - sent] = queue_[i];
  queue_size_ -= sent;
}

}  // namespace vf::runtime
