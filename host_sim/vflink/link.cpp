#include "link.hpp"

#include "vf/board/host/link_device.hpp"
#include "vf/guidance.hpp"
#include "vf/parameters.hpp"
#include "vf/runtime/controller.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

namespace vflink {
namespace {

using vf::protocol::MessageId;

int remaining_ms(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  return left.count() < 0 ? 0 : static_cast<int>(left.count());
}

std::string vec(const float (&v)[3]) {
  char b[96];
  std::snprintf(b, sizeof b, "[%.6g %.6g %.6g]", static_cast<double>(v[0]), static_cast<double>(v[1]),
                static_cast<double>(v[2]));
  return b;
}

std::string fault_bits(std::uint32_t bits) {
  if (bits == 0) return "none";
  std::string s;
  for (std::size_t b = 0; b < 32; ++b) {
    if ((bits & (1U << b)) == 0) continue;
    if (!s.empty()) s += ",";
    s += vf::runtime::fault_name(b);
  }
  return s;
}

}  // namespace

std::string Answer::text() const {
  switch (kind) {
    case Kind::Ack: return "ack";
    case Kind::Timeout: return "no answer (timeout)";
    case Kind::LinkDown: return "link down";
    case Kind::Nack: break;
  }
  std::string t = std::string("nack ") + vf::protocol::nack_reason_name(nack.reason) + " (detail " +
                  std::to_string(nack.detail) + ")";
  if (nack.reason == static_cast<std::uint8_t>(vf::protocol::NackReason::FieldInvalid)) {
    char field[160];
    vf::describe_field_detail(nack.detail, field, sizeof field);
    t += std::string(": ") + field;
  }
  return t;
}

Link::~Link() {
  if (fd_ >= 0) ::close(fd_);
  if (keep_open_ >= 0) ::close(keep_open_);
}

bool Link::open(const std::string& spec, int baud) {
  vf::board::host::OpenedLink l = vf::board::host::open_link(spec, baud);
  if (l.fd < 0) {
    error_ = l.error;
    return false;
  }
  adopt(l.fd);
  keep_open_ = l.keep_open;
  peer_ = l.peer;
  // A lone delimiter flushes whatever noise the far decoder heard before us.
  const std::uint8_t flush = vf::protocol::kDelimiter;
  return write_all(&flush, 1);
}

void Link::adopt(int fd) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
  const int flags = fcntl(fd, F_GETFL, 0);
  if (flags >= 0) (void)fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  down_ = false;
}

bool Link::write_all(const std::uint8_t* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size && !down_) {
    const ssize_t n = ::write(fd_, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      pollfd p{fd_, POLLOUT, 0};
      (void)::poll(&p, 1, 100);
      continue;
    }
    down_ = true;
    error_ = "write failed";
  }
  return !down_;
}

std::vector<Frame> Link::receive(int timeout_ms) {
  std::vector<Frame> frames;
  if (!up()) return frames;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (frames.empty()) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, remaining_ms(deadline));
    if (r <= 0) break;
    std::uint8_t buf[4096];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR && errno != EWOULDBLOCK)) {
      down_ = true;
      break;
    }
    for (ssize_t i = 0; i < n; ++i) {
      if (!decoder_.push(buf[i])) continue;
      const vf::protocol::FrameView& v = decoder_.frame();
      (void)sequence_.observe(v.sequence);
      frames.push_back({v.id, v.sequence, std::vector<std::uint8_t>(v.payload, v.payload + v.payload_size)});
    }
    if (remaining_ms(deadline) == 0) break;
  }
  return frames;
}

void Link::drain(std::vector<Frame>* others) {
  // Bounded (a peer that writes faster than this reads cannot hold it up):
  // at most this many batches, each up to one 4 KiB read.
  for (int batch = 0; batch < 1024; ++batch) {
    std::vector<Frame> frames = receive(0);
    if (frames.empty()) return;
    if (others != nullptr) others->insert(others->end(), frames.begin(), frames.end());
  }
}

Answer Link::down_answer() const {
  Answer a;
  a.kind = Answer::Kind::LinkDown;
  return a;
}

Answer Link::wait_answer(std::uint8_t id, std::uint16_t seq, int timeout_ms, std::vector<Frame>* others) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  Answer answer;
  while (up()) {
    const int left = remaining_ms(deadline);
    if (left == 0) return answer;
    for (const Frame& f : receive(left)) {
      vf::protocol::Ack ack;
      vf::protocol::Nack nack;
      if (f.as(ack) && ack.acked_id == id && ack.acked_sequence == seq) {
        answer.kind = Answer::Kind::Ack;
      } else if (f.as(nack) && nack.acked_id == id && nack.acked_sequence == seq) {
        answer.kind = Answer::Kind::Nack;
        answer.nack = nack;
      } else if (others != nullptr) {
        others->push_back(f);
      }
    }
    if (answer.kind != Answer::Kind::Timeout) return answer;
  }
  return down_answer();
}

Answer upload_task(Link& link, const vf::protocol::TaskPlan& plan, int timeout_ms,
                   std::string* failed_part) {
  Answer a;
  a.kind = Answer::Kind::Ack;
  for (std::size_t k = 0; k < vf::protocol::task_part_count(plan); ++k) {
    const vf::protocol::TaskUpload part = vf::protocol::task_part(plan, k);
    a = link.request(part, timeout_ms);
    if (a.ok()) continue;
    if (failed_part != nullptr) {
      switch (static_cast<vf::protocol::TaskPart>(part.part)) {
        case vf::protocol::TaskPart::Begin: *failed_part = "begin"; break;
        case vf::protocol::TaskPart::Segment: *failed_part = "segment " + std::to_string(part.segment.index); break;
        case vf::protocol::TaskPart::Vertices: *failed_part = "vertices " + std::to_string(part.first_vertex); break;
        case vf::protocol::TaskPart::Commit: *failed_part = "commit"; break;
      }
    }
    return a;
  }
  return a;
}

std::string Flushed::describe() const {
  if (telemetry == 0) return "";
  char b[96];
  std::snprintf(b, sizeof b, " (telemetry t=%.3f..%.3f s)", static_cast<double>(oldest_us) * 1e-6,
                static_cast<double>(newest_us) * 1e-6);
  return b;
}

Flushed flush_stale(Link& link, int window_ms) {
  Flushed out;
  std::vector<Frame> frames;
  link.drain(&frames);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(window_ms);
  for (int left = remaining_ms(deadline); left > 0 && link.up(); left = remaining_ms(deadline)) {
    std::vector<Frame> more = link.receive(left);
    frames.insert(frames.end(), more.begin(), more.end());
  }
  for (const Frame& f : frames) {
    ++out.frames;
    vf::protocol::Telemetry t;
    if (!f.as(t)) continue;
    out.oldest_us = out.telemetry == 0 ? t.time_us : std::min(out.oldest_us, t.time_us);
    out.newest_us = out.telemetry == 0 ? t.time_us : std::max(out.newest_us, t.time_us);
    ++out.telemetry;
  }
  return out;
}

std::string FrameAge::observe(const Frame& f, std::chrono::steady_clock::time_point received) {
  vf::protocol::Telemetry t;
  if (!f.as(t)) return "";
  double age_s = 0;
  if (have_) {
    const double since_s = std::chrono::duration<double>(received - newest_at_).count();
    age_s = static_cast<double>(newest_us_) * 1e-6 + since_s - static_cast<double>(t.time_us) * 1e-6;
  }
  if (!have_ || age_s < 0) {
    have_ = true;
    newest_us_ = t.time_us;
    newest_at_ = received;
    age_s = 0;
  }
  char b[48];
  std::snprintf(b, sizeof b, "age_s=%.3f ", age_s);
  return b;
}

std::string describe(const Frame& f) {
  char b[768];
  vf::protocol::Telemetry t;
  vf::protocol::Ack ack;
  vf::protocol::Nack nack;
  vf::protocol::FaultReport fr;
  vf::protocol::HilActuation ha;
  if (f.as(t)) {
    std::snprintf(b, sizeof b,
                  // Units in the names, as in trace.csv: t_s, x_m, v_m_s, f_N, ...
                  "telemetry tick=%u t_s=%.6f state=%s mode=%s seg=%u x_m=%s v_m_s=%s f_N=%s v_cmd_m_s=%s "
                  "error_m=%s x_d_m=%s duty_frac=%s k_f_ratio=%.4g c_tau_eff=%.4g s_hat_m=%.6g vision_seq=%u "
                  "vision_age_s=%.3f path_vertices=%u frames_dropped=%u faults=%s%s%s%s%s",
                  t.tick, static_cast<double>(t.time_us) * 1e-6,
                  vf::runtime::run_state_name(static_cast<vf::runtime::RunState>(t.run_state)),
                  vf::mode_name(static_cast<vf::Mode>(t.mode)), t.segment_index, vec(t.x_m).c_str(),
                  vec(t.v_mps).c_str(), vec(t.f_n).c_str(), vec(t.v_cmd_mps).c_str(), vec(t.error_m).c_str(),
                  vec(t.x_d_m).c_str(), vec(t.duty).c_str(), static_cast<double>(t.k_f),
                  static_cast<double>(t.c_tau_eff), static_cast<double>(t.s_hat_m), t.vision_sequence,
                  static_cast<double>(t.vision_age_s), t.path_vertices, t.frames_dropped,
                  fault_bits(t.faults).c_str(), (t.flags & vf::protocol::kTelemetryClamped) ? " clamped" : "",
                  (t.flags & vf::protocol::kTelemetryVisionStale) ? " vision-stale" : "",
                  (t.flags & vf::protocol::kTelemetryDutySaturated) ? " saturated" : "",
                  (t.flags & vf::protocol::kTelemetryStalled) ? " stalled" : "");
  } else if (f.as(ack)) {
    std::snprintf(b, sizeof b, "ack %s seq=%u", vf::protocol::message_name(ack.acked_id), ack.acked_sequence);
  } else if (f.as(nack)) {
    std::snprintf(b, sizeof b, "nack %s seq=%u reason=%s detail=%u", vf::protocol::message_name(nack.acked_id),
                  nack.acked_sequence, vf::protocol::nack_reason_name(nack.reason), nack.detail);
  } else if (f.as(fr)) {
    std::snprintf(b, sizeof b, "fault tick=%u cause=%s value=%g latched=%s", fr.tick,
                  vf::runtime::fault_name(fr.code), static_cast<double>(fr.value), fault_bits(fr.latched).c_str());
  } else if (f.as(ha)) {
    std::snprintf(b, sizeof b, "hil-actuation tick=%u duty_frac=%s flags=0x%02x", ha.tick, vec(ha.duty).c_str(), ha.flags);
  } else {
    std::snprintf(b, sizeof b, "%s seq=%u (%zu bytes)", vf::protocol::message_name(f.id), f.sequence,
                  f.payload.size());
  }
  return b;
}

}  // namespace vflink
