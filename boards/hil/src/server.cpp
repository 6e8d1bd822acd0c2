#include "vf/hil/server.hpp"

#include "vf/protocol/crc16.hpp"
#include "vf/protocol/messages.hpp"

#include <new>

namespace vf::hil {
namespace {

using protocol::FrameView;
using protocol::MessageId;

// Waiting for the world is this firmware's normal state: a session sets up
// and the world computes between ticks. The watchdog still catches a loop
// that hangs anywhere else.
constexpr std::uint32_t kSetupWaitUs = 100'000;

unsigned flag_if(bool on, unsigned flag) { return on ? flag : 0U; }

void copy_text(std::uint8_t* out, std::size_t capacity, std::size_t& at, const char* s) {
  if (s == nullptr) return;
  for (; *s != '\0' && at + 1 < capacity; ++s) out[at++] = static_cast<std::uint8_t>(*s);
}

}  // namespace

Server::Server(const Board& board) : board_(board), gate_(board.host_link, board.clock, board.platform) {}

std::uint32_t Server::bad_frames() const { return decoder_.counters().dropped() + malformed_; }

template <class M>
void Server::send(const M& m) {
  std::uint8_t wire[protocol::kMaxWireFrame];
  const std::size_t n = encoder_.encode(m, wire, sizeof wire);
  std::size_t sent = 0;
  const std::uint64_t start_us = board_.clock.now_us();
  while (sent < n) {
    sent += board_.hil_link.write(wire + sent, n - sent);
    if (elapsed_us(board_.clock, start_us) > start_.timeout_us + kSetupWaitUs || board_.platform.should_stop()) return;
  }
}

Server::Next Server::next_frame(std::uint64_t deadline_us) {
  for (;;) {
    while (rx_pos_ < rx_size_) {
      if (decoder_.push(rx_[rx_pos_++])) return Next::Frame;
    }
    rx_pos_ = 0;
    rx_size_ = board_.hil_link.read(rx_, sizeof rx_);
    if (rx_size_ > 0) continue;
    if (board_.platform.should_stop()) return Next::Stop;
    const std::uint64_t now = board_.clock.now_us();
    if (now >= deadline_us) return Next::Timeout;
    board_.watchdog.kick();
    const std::uint64_t left = deadline_us - now;
    board_.platform.wait_for_input(left > kSetupWaitUs ? kSetupWaitUs : static_cast<std::uint32_t>(left));
  }
}

bool Server::is_setup_frame() const {
  const std::uint8_t id = decoder_.frame().id;
  return id == static_cast<std::uint8_t>(MessageId::HilConfigImage) ||
         id == static_cast<std::uint8_t>(MessageId::HilPath) || id == static_cast<std::uint8_t>(MessageId::HilStart);
}

void Server::run() {
  for (;;) {
    if (!pending_setup_) {
      const Next n = next_frame(board_.clock.now_us() + kSetupWaitUs);
      if (n == Next::Stop) return;
      if (n == Next::Timeout) continue;
      if (!is_setup_frame()) continue;  // a sensing frame between sessions: no session to tick
    }
    pending_setup_ = false;
    take_setup_frame();
  }
}

void Server::take_setup_frame() {
  const FrameView& f = decoder_.frame();
  if (f.id == static_cast<std::uint8_t>(MessageId::HilConfigImage)) {
    protocol::HilConfigImage m;
    if (!protocol::decode_message(f, m)) {
      ++malformed_;
      image_bad_ = true;
      return;
    }
    // A session's setup starts with the image at offset 0; chunks come in order.
    if (m.offset == 0) {
      image_size_ = 0;
      image_bad_ = false;
      vertex_count_ = 0;
      vertex_crc_ = protocol::kCrcInit;
      path_bad_ = false;
      destroy_runtime();
      board_.path.clear();
    }
    if (m.offset != image_size_ || image_size_ + m.count > sizeof image_) {
      image_bad_ = true;
      return;
    }
    for (std::size_t i = 0; i < m.count; ++i) image_[image_size_ + i] = m.data[i];
    image_size_ += m.count;
    return;
  }
  if (f.id == static_cast<std::uint8_t>(MessageId::HilPath)) {
    protocol::HilPath m;
    if (!protocol::decode_message(f, m)) {
      ++malformed_;
      path_bad_ = true;
      return;
    }
    if (m.first_vertex != vertex_count_) {
      if (!path_bad_) path_bad_index_ = vertex_count_;
      path_bad_ = true;
      return;
    }
    for (std::size_t i = 0; i < m.count; ++i) {
      const Vec3 p(m.vertices[i][0], m.vertices[i][1], m.vertices[i][2]);
      if (board_.path.append(p) != PathAppend::Ok && !path_bad_) {
        path_bad_ = true;
        path_bad_index_ = static_cast<std::uint16_t>(vertex_count_ + i);
      }
    }
    vertex_crc_ = protocol::vertex_crc(vertex_crc_, m.vertices, m.count);
    vertex_count_ = static_cast<std::uint16_t>(vertex_count_ + m.count);
    return;
  }
  // HilStart.
  if (!protocol::decode_message(f, start_)) {
    ++malformed_;
    answer_ready(protocol::HilResult::BadImage, 0, "HilStart", "malformed");
    return;
  }
  start_session();
}

void Server::answer_ready(protocol::HilResult result, std::uint16_t detail, const char* a, const char* b) {
  protocol::HilReady r;
  r.result = static_cast<std::uint8_t>(result);
  r.detail = detail;
  std::size_t at = 0;
  copy_text(r.text, sizeof r.text, at, a);
  if (b != nullptr) {
    copy_text(r.text, sizeof r.text, at, ": ");
    copy_text(r.text, sizeof r.text, at, b);
  }
  send(r);
}

void Server::destroy_runtime() {
  if (runtime_live_) runtime().~Runtime();
  runtime_live_ = false;
}

void Server::start_session() {
  using protocol::HilResult;
  const auto mode = static_cast<protocol::HilMode>(start_.mode);
  if (mode != protocol::HilMode::LockStep && mode != protocol::HilMode::FreeRunning) {
    answer_ready(HilResult::BadMode, start_.mode, "mode", "neither lock-step (0) nor free-running (1)");
    return;
  }
  if (image_bad_ || image_size_ != start_.image_size ||
      protocol::crc16_update(protocol::kCrcInit, image_, image_size_) != start_.image_crc) {
    answer_ready(HilResult::BadImage, static_cast<std::uint16_t>(image_size_), "configuration image",
                 "chunks missing, out of order, or a CRC mismatch");
    return;
  }
  if (!runtime::decode_config(image_, image_size_, config_)) {
    answer_ready(HilResult::BadImage, static_cast<std::uint16_t>(image_size_), "configuration image",
                 "not a version-1 configuration of this firmware");
    return;
  }
  if (path_bad_ || vertex_count_ != start_.vertex_count || vertex_crc_ != start_.vertex_crc) {
    answer_ready(HilResult::BadPath, path_bad_ ? path_bad_index_ : vertex_count_, "path",
                 "vertices missing, out of order, refused, or a CRC mismatch");
    return;
  }
  destroy_runtime();
  board_.tracker.reset();
  sensing_ = SensingInput();
  motors_ = board::sim::MemoryMotorPwm();
  world_clock_.set_us(0);
  gate_.reset(start_.timeout_us);
  const bool lock_step = mode == protocol::HilMode::LockStep;
  const hal::Devices devices{sensing_.encoders,
                             sensing_.force,
                             motors_,
                             lock_step ? static_cast<hal::SerialPort&>(gate_) : board_.host_link,
                             lock_step ? static_cast<hal::Clock&>(world_clock_) : board_.clock,
                             board_.watchdog};
  ::new (static_cast<void*>(runtime_storage_)) runtime::Runtime(devices, board_.path, board_.tracker);
  runtime_live_ = true;
  const vf::ConfigError e = runtime().configure(config_);
  if (!e.ok()) {
    destroy_runtime();
    answer_ready(HilResult::Rejected, static_cast<std::uint16_t>(e.index < 0 ? 0 : e.index), e.field, e.problem);
    return;
  }
  ++sessions_;
  answer_ready(HilResult::Ready, 0, "ready", nullptr);
  if (lock_step) {
    run_lock_step();
  } else {
    run_free_running();
  }
}

void Server::tick_and_answer(std::uint32_t tick, bool timed_out) {
  runtime().tick();
  ++ticks_;
  const runtime::StateRecord& s = runtime().controller().state();
  protocol::HilActuation a;
  a.tick = tick;
  a.time_us = s.time_us;
  a.flags = static_cast<std::uint8_t>(flag_if(motors_.enabled(), protocol::kHilEnabled) |
                                      flag_if(motors_.brake(), protocol::kHilBrake) |
                                      flag_if(s.fixture.reached || s.fixture.mode == Mode::Reached, protocol::kHilReached) |
                                      flag_if(timed_out, protocol::kHilSensingTimeout));
  a.run_state = static_cast<std::uint8_t>(s.run_state);
  a.mode = static_cast<std::uint8_t>(s.fixture.mode);
  a.task_segment = s.fixture.task_segment;
  a.faults = s.faults;
  a.host_tx_bytes = gate_.tx_total();
  a.hil_frames_dropped = bad_frames();
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    a.x_m[i] = s.sensed.x_m(static_cast<Eigen::Index>(i));
    a.duty[i] = motors_.duty()[i];
  }
  send(a);
}

Server::Next Server::next_sensing(std::uint64_t deadline_us, protocol::HilSensing& m) {
  for (;;) {
    const Next n = next_frame(deadline_us);
    if (n != Next::Frame) return n;
    if (is_setup_frame()) {
      pending_setup_ = true;
      return Next::Setup;
    }
    if (decoder_.frame().id != static_cast<std::uint8_t>(MessageId::HilSensing)) continue;
    if (protocol::decode_message(decoder_.frame(), m)) return Next::Frame;
    ++malformed_;  // as if lost: no tick for it
  }
}

void Server::run_lock_step() {
  std::uint32_t expected_tick = 0;
  const auto period_us = static_cast<std::uint64_t>(1e6F / config_.rate_hz + 0.5F);
  for (;;) {
    protocol::HilSensing m;
    const Next n = next_sensing(board_.clock.now_us() + start_.timeout_us, m);
    if (n == Next::Stop || n == Next::Setup) return;
    if (n == Next::Frame) {
      sensing_.set(m);
      world_clock_.set_us(m.time_us);
      gate_.allow(m.host_rx_bytes);
      expected_tick = m.tick + 1U;
      tick_and_answer(m.tick, false);
      continue;
    }
    // No sensing in time: the tick runs on a timeout status, on the clock
    // the world would have had.
    ++sensing_timeouts_;
    sensing_.set_timed_out();
    world_clock_.set_us(world_clock_.now_us() + period_us);
    tick_and_answer(expected_tick, true);
    ++expected_tick;
  }
}

void Server::run_free_running() {
  const auto period_us = static_cast<std::uint64_t>(1e6F / config_.rate_hz + 0.5F);
  // The clock starts with the world's first sensing: ticks before it would
  // see no device at all (counts 0, codes 0) and fault on the first real one.
  for (;;) {
    protocol::HilSensing first;
    const Next n = next_sensing(board_.clock.now_us() + start_.timeout_us, first);
    if (n == Next::Stop || n == Next::Setup) return;
    if (n == Next::Frame) {
      sensing_.set(first);
      break;
    }
  }
  std::uint64_t next_tick_us = board_.clock.now_us();
  std::uint64_t last_sensing_us = board_.clock.now_us();
  for (;;) {
    protocol::HilSensing m;
    const Next n = next_sensing(next_tick_us, m);
    if (n == Next::Stop || n == Next::Setup) return;
    if (n == Next::Frame) {
      sensing_.set(m);
      last_sensing_us = board_.clock.now_us();
      continue;
    }
    const std::uint64_t now = board_.clock.now_us();
    const bool timed_out = elapsed_us(board_.clock, last_sensing_us) > start_.timeout_us;
    if (timed_out) {
      ++sensing_timeouts_;
      sensing_.set_timed_out();
    }
    tick_and_answer(sensing_.sensing().tick, timed_out);
    // A late tick does not make the next ones early (no catch-up burst).
    next_tick_us += period_us;
    if (next_tick_us <= now) next_tick_us = now + period_us;
  }
}

}  // namespace vf::hil
