#include "vfsim/world/hil.hpp"

#include "vf/board/host/link_device.hpp"
#include "vf/closest_point.hpp"
#include "vf/protocol/crc16.hpp"
#include "vf/link/config_image.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace vfsim::world {

namespace {

void check_interrupt() {
  if (interrupted()) throw std::runtime_error("interrupted");
}

using SteadyClock = std::chrono::steady_clock;

// The build's own firmware, found from this executable's place in the build
// tree: build/<preset>/host_sim/vfsim -> build/<preset>/boards/host/... and
// build/mps2_an386/boards/mps2_an386/mps2_an386-hil.elf.
std::string default_firmware(const std::string& target) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path preset_dir = exe.parent_path().parent_path();
  if (target == "host-process") return (preset_dir / "boards/host/vf_firmware_host").string();
  return (preset_dir.parent_path() / "mps2_an386/boards/mps2_an386/mps2_an386-hil.elf").string();
}

int connect_with_retry(const std::string& path, double timeout_s, ChildProcess& child, std::string* error) {
  const auto t0 = SteadyClock::now();
  for (;;) {
    vf::board::host::OpenedLink l = vf::board::host::open_link("unix:" + path, 0);
    if (l.fd >= 0) return l.fd;
    *error = l.error;
    if (child.exited()) {
      *error = "the target exited before " + path + " was ready";
      return -1;
    }
    if (seconds_since(t0) > timeout_s || interrupted()) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// Reads "key: value" from the child's stdout, with a time-out.
std::string read_line_value(int fd, const std::string& key, double timeout_s, std::string& buffer) {
  const auto t0 = SteadyClock::now();
  for (;;) {
    for (std::size_t nl = buffer.find('\n'); nl != std::string::npos; nl = buffer.find('\n')) {
      const std::string line = buffer.substr(0, nl);
      buffer.erase(0, nl + 1);
      if (line.rfind(key + ": ", 0) == 0) return line.substr(key.size() + 2);
    }
    if (!wait_readable(fd, t0, timeout_s)) return "";
    char b[256];
    const ssize_t n = ::read(fd, b, sizeof b);
    if (n <= 0) return "";
    buffer.append(b, static_cast<std::size_t>(n));
  }
}

}  // namespace

// ---------------------------------------------------------------- target

HilTarget::HilTarget(const HilOptions& opt) {
  namespace hb = vf::board::host;
  if (opt.target == "qemu") {
    const std::string elf = opt.firmware.empty() ? default_firmware("qemu") : opt.firmware;
    if (!std::filesystem::exists(elf))
      throw std::runtime_error("the QEMU firmware " + elf +
                               " does not exist (build it: cmake --workflow --preset mps2_an386, or pass --firmware)");
    char tmpl[] = "/tmp/vfsim-hil-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) throw std::runtime_error(std::string("mkdtemp: ") + std::strerror(errno));
    dir_ = tmpl;
    const std::string s0 = dir_ + "/uart0.sock", s1 = dir_ + "/uart1.sock";
    // QEMU listens and waits for both links before the guest runs; the
    // firmware's semihosting text goes to the log.
    std::vector<std::string> argv{"qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none", "-semihosting-config",
           "enable=on,target=native", "-chardev", "socket,id=u0,path=" + s0 + ",server=on,wait=on", "-serial",
           "chardev:u0", "-chardev", "socket,id=u1,path=" + s1 + ",server=on,wait=on", "-serial", "chardev:u1",
           "-kernel", elf};
    spawn(argv, opt.log_path, false);
    std::string error;
    host_fd_ = connect_with_retry(s0, 10.0, child_, &error);
    if (host_fd_ >= 0) hil_fd_ = connect_with_retry(s1, 10.0, child_, &error);
    if (hil_fd_ < 0) {
      stop_child();
      throw std::runtime_error("QEMU's UART sockets: " + error);
    }
    description_ = "qemu-system-arm -M mps2-an386 -kernel " + elf;
  } else if (opt.target == "host-process") {
    const std::string exe = opt.firmware.empty() ? default_firmware("host-process") : opt.firmware;
    if (!std::filesystem::exists(exe))
      throw std::runtime_error("the host firmware " + exe + " does not exist (build the host preset, or pass --firmware)");
    spawn({exe, "--link", "pty", "--hil", "pty"}, opt.log_path, true);
    std::string buffer;
    const std::string host_pty = read_line_value(child_stdout_, "link", 10.0, buffer);
    const std::string hil_pty = read_line_value(child_stdout_, "hil", 10.0, buffer);
    if (host_pty.empty() || hil_pty.empty()) {
      stop_child();
      throw std::runtime_error(exe + " did not print its two ptys (link: and hil:)");
    }
    hb::OpenedLink h = hb::open_link(host_pty, opt.baud);
    hb::OpenedLink l = hb::open_link(hil_pty, opt.baud);
    if (h.fd < 0 || l.fd < 0) {
      stop_child();
      throw std::runtime_error("opening the firmware's ptys: " + h.error + l.error);
    }
    host_fd_ = h.fd;
    hil_fd_ = l.fd;
    description_ = exe + " --link pty --hil pty";
  } else {
    if (opt.host_link_tty.empty())
      throw std::runtime_error("a board target needs --host-link TTY (its host link) besides " + opt.target +
                               " (its HIL link)");
    hb::OpenedLink l = hb::open_link(opt.target, opt.baud);
    if (l.fd < 0) throw std::runtime_error(l.error);
    hb::OpenedLink h = hb::open_link(opt.host_link_tty, opt.baud);
    if (h.fd < 0) {
      ::close(l.fd);
      throw std::runtime_error(h.error);
    }
    host_fd_ = h.fd;
    hil_fd_ = l.fd;
    description_ = "board: HIL link " + opt.target + ", host link " + opt.host_link_tty;
  }
}

void HilTarget::spawn(const std::vector<std::string>& argv, const std::string& log_path, bool capture_stdout) {
  // The firmware's own output goes to the log; the host process's stdout
  // (its pty lines) comes back through a pipe.
  const int log = log_path.empty() ? -1 : open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  int out_pipe[2] = {-1, -1};
  if (capture_stdout && pipe2(out_pipe, O_CLOEXEC) != 0) {
    if (log >= 0) ::close(log);
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
  try {
    child_.start(argv, ChildStdio{ChildStdio::kNull, capture_stdout ? out_pipe[1] : log, log});
  } catch (const std::runtime_error&) {
    for (int fd : {log, out_pipe[0], out_pipe[1]})
      if (fd >= 0) ::close(fd);
    throw;
  }
  for (int fd : {log, out_pipe[1]})
    if (fd >= 0) ::close(fd);
  child_stdout_ = out_pipe[0];
}

void HilTarget::stop_child() {
  child_.stop();
  if (child_stdout_ >= 0) ::close(child_stdout_);
  child_stdout_ = -1;
}

HilTarget::~HilTarget() {
  if (host_fd_ >= 0) ::close(host_fd_);
  if (hil_fd_ >= 0) ::close(hil_fd_);
  stop_child();
  if (!dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
}

// ------------------------------------------------------------ controller

HilController::HilController(const ControllerSpec& cfg, double tick_hz, double tare_s, const HilOptions& opt)
    : opt_(opt), target_(std::make_unique<HilTarget>(opt)), feed_(cfg) {
  if (!opt.host_stream_path.empty()) {
    host_stream_ = std::fopen(opt.host_stream_path.c_str(), "wb");
    if (host_stream_ == nullptr)
      throw std::runtime_error("cannot write " + opt.host_stream_path + ": " + std::strerror(errno));
  }
  configure(cfg, tick_hz, tare_s);
}

HilController::~HilController() {
  if (host_stream_ != nullptr) std::fclose(host_stream_);
}

void HilController::write_all(int fd, const std::uint8_t* data, std::size_t size, const char* what) {
  const auto t0 = SteadyClock::now();
  std::size_t done = 0;
  while (done < size) {
    check_interrupt();
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
      throw std::runtime_error(std::string("writing the ") + what + ": " + std::strerror(errno));
    if (seconds_since(t0) > opt_.timeout_s) throw std::runtime_error(std::string("the ") + what + " does not take bytes");
    pollfd p{fd, POLLOUT, 0};
    poll(&p, 1, 10);
  }
}

template <class M>
void HilController::send_hil(const M& m) {
  std::uint8_t wire[vf::protocol::kMaxWireFrame];
  const std::size_t n = hil_encoder_.encode(m, wire, sizeof wire);
  write_all(target_->hil_fd(), wire, n, "HIL link");
}

bool HilController::read_frame(int fd, vf::protocol::FrameDecoder& d, std::vector<std::uint8_t>& pending,
                               double timeout_s, const char* what) {
  const auto t0 = SteadyClock::now();
  std::size_t used = 0;
  for (;;) {
    while (used < pending.size()) {
      if (d.push(pending[used++])) {
        pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(used));
        return true;
      }
    }
    pending.clear();
    used = 0;
    if (!wait_readable(fd, t0, timeout_s)) {
      check_interrupt();
      return false;
    }
    std::uint8_t b[4096];
    const ssize_t n = ::read(fd, b, sizeof b);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR))
      throw std::runtime_error(std::string("the firmware closed its ") + what);
    if (n > 0) pending.assign(b, b + n);
  }
}

void HilController::configure(const ControllerSpec& cfg, double tick_hz, double tare_s) {
  namespace p = vf::protocol;
  std::uint8_t image[vf::runtime::kMaxConfigImage];
  const std::size_t size = vf::runtime::encode_config(runtime_config(cfg, tick_hz, tare_s), image, sizeof image);
  if (size == 0) throw std::runtime_error("the configuration image does not fit");
  for (std::size_t off = 0; off < size; off += p::kMaxConfigChunk) {
    p::HilConfigImage m;
    m.offset = static_cast<std::uint16_t>(off);
    m.count = static_cast<std::uint8_t>(std::min(p::kMaxConfigChunk, size - off));
    std::memcpy(m.data, image + off, m.count);
    send_hil(m);
  }
  // The path exactly as the in-process runtime holds it.
  auto path = std::make_unique<vf::PathBuffer<>>();
  fill_path(*path, cfg.path_m);
  std::vector<std::array<float, 3>> vertices(path->size());
  for (std::size_t i = 0; i < path->size(); ++i)
    for (int c = 0; c < 3; ++c) vertices[i][static_cast<std::size_t>(c)] = path->vertex(i)(c);
  std::uint16_t crc = p::kCrcInit;
  for (std::size_t first = 0; first < vertices.size(); first += p::kMaxVerticesPerChunk) {
    p::HilPath m;
    m.first_vertex = static_cast<std::uint16_t>(first);
    m.count = static_cast<std::uint8_t>(std::min(p::kMaxVerticesPerChunk, vertices.size() - first));
    for (std::size_t i = 0; i < m.count; ++i)
      for (std::size_t c = 0; c < 3; ++c) m.vertices[i][c] = vertices[first + i][c];
    crc = p::vertex_crc(crc, m.vertices, m.count);
    send_hil(m);
  }
  p::HilStart start;
  start.mode = static_cast<std::uint8_t>(opt_.mode);
  start.image_size = static_cast<std::uint16_t>(size);
  start.image_crc = p::crc16_update(p::kCrcInit, image, size);
  start.vertex_count = static_cast<std::uint16_t>(vertices.size());
  start.vertex_crc = crc;
  // Lock-step: the firmware waits this long for a HilSensing before the
  // tick becomes a timeout. Free-running: 10 periods of silence.
  start.timeout_us = opt_.mode == p::HilMode::LockStep ? static_cast<std::uint32_t>(opt_.timeout_s * 1e6)
                                                       : static_cast<std::uint32_t>(10e6 / tick_hz);
  send_hil(start);
  for (;;) {
    if (!read_frame(target_->hil_fd(), hil_decoder_, hil_pending_, 10.0, "HIL link"))
      throw std::runtime_error("the firmware did not answer HilStart (is it the HIL image?)");
    p::HilReady r;
    if (!p::decode_message(hil_decoder_.frame(), r)) continue;
    const std::string text(reinterpret_cast<const char*>(r.text),
                           strnlen(reinterpret_cast<const char*>(r.text), sizeof r.text));
    if (r.result == static_cast<std::uint8_t>(p::HilResult::Ready)) return;
    throw std::invalid_argument("the firmware refuses the session (result " + std::to_string(r.result) +
                                ", detail " + std::to_string(r.detail) + "): " + text);
  }
}

void HilController::take_host_bytes(const std::uint8_t* data, std::size_t n) {
  tx_hash_.update(data, n);
  if (host_stream_ != nullptr) std::fwrite(data, 1, n, host_stream_);
  host_tx_total_ += static_cast<std::uint32_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!host_decoder_.push(data[i])) continue;
    vf::protocol::Telemetry t;
    if (!vf::protocol::decode_message(host_decoder_.frame(), t)) continue;
    auto v3 = [](const float (&v)[3]) {
      return Vec3d(static_cast<double>(v[0]), static_cast<double>(v[1]), static_cast<double>(v[2]));
    };
    // What only the (decimated) telemetry says; held between frames.
    st_.f = v3(t.f_n);
    st_.v_est = v3(t.v_mps);
    st_.v_cmd = v3(t.v_cmd_mps);
    st_.x_d = v3(t.x_d_m);
    st_.error = v3(t.error_m);
    st_.c_tau_eff = static_cast<double>(t.c_tau_eff);
    st_.have_vision = (t.flags & vf::protocol::kTelemetryVisionStale) == 0;
  }
}

void HilController::drain_host_link(std::uint32_t total, double timeout_s) {
  const auto t0 = SteadyClock::now();
  while (host_tx_total_ < total) {
    if (!wait_readable(target_->host_fd(), t0, timeout_s)) {
      check_interrupt();
      throw std::runtime_error("the firmware's host link delivered " + std::to_string(host_tx_total_) + " of " +
                               std::to_string(total) + " bytes");
    }
    std::uint8_t b[4096];
    const std::size_t want = std::min<std::size_t>(sizeof b, total - host_tx_total_);
    const ssize_t n = ::read(target_->host_fd(), b, want);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR))
      throw std::runtime_error("the firmware closed its host link");
    if (n > 0) take_host_bytes(b, static_cast<std::size_t>(n));
  }
}

const ControllerState& HilController::step(const ControllerInput& in, double dt_s) {
  (void)dt_s;
  namespace p = vf::protocol;
  const bool lock_step = opt_.mode == p::HilMode::LockStep;
  // Host link first (Start, measurements): the same bytes as in-process.
  ControllerInput feed_in = in;
  if (!lock_step && feed_in.new_measurement) {
    // Free-running: the firmware's clock is its own; capture times go onto it.
    feed_in.measurement.capture_time_s += static_cast<double>(firmware_time_offset_us_) * 1e-6;
  }
  host_bytes_.clear();
  feed_.append(feed_in, st_.x_a, host_bytes_);
  if (in.link_bytes != nullptr) host_bytes_.insert(host_bytes_.end(), in.link_bytes->begin(), in.link_bytes->end());
  if (!host_bytes_.empty()) write_all(target_->host_fd(), host_bytes_.data(), host_bytes_.size(), "host link");
  host_rx_total_ += static_cast<std::uint32_t>(host_bytes_.size());

  p::HilSensing s;
  s.tick = static_cast<std::uint32_t>(tick_);
  s.time_us = static_cast<std::uint64_t>(std::llround(in.t_s * 1e6));
  s.host_rx_bytes = host_rx_total_;
  for (std::size_t i = 0; i < 3; ++i) s.encoder_counts[i] = static_cast<std::uint32_t>(in.counts[i]);
  s.force_status = in.force_saturated ? static_cast<std::uint8_t>(vf::hal::kForceSaturated) : std::uint8_t{0};
  s.force_channels = static_cast<std::uint8_t>(kForceChannels);
  for (std::size_t i = 0; i < kForceChannels; ++i) s.force_codes[i] = in.force_codes[i];
  std::uint8_t wire[p::kMaxWireFrame];
  const std::size_t n = hil_encoder_.encode(s, wire, sizeof wire);
  if (tick_ == opt_.corrupt_sensing_tick) wire[n / 2] ^= 0x5A;  // the CRC no longer matches: the firmware must drop it
  write_all(target_->hil_fd(), wire, n, "HIL link");

  // The tick's answer. Lock-step: exactly this tick's; free-running: the next one.
  p::HilActuation a;
  for (;;) {
    if (!read_frame(target_->hil_fd(), hil_decoder_, hil_pending_, opt_.timeout_s + 5.0, "HIL link"))
      throw std::runtime_error("no HilActuation for tick " + std::to_string(tick_) + " within " +
                               std::to_string(opt_.timeout_s + 5.0) + " s");
    if (!p::decode_message(hil_decoder_.frame(), a)) continue;
    if (!lock_step || a.tick == static_cast<std::uint32_t>(tick_)) break;
  }
  if (!lock_step && tick_ == 0) firmware_time_offset_us_ = a.time_us;
  if ((a.flags & p::kHilSensingTimeout) != 0) ++sensing_timeouts_;
  firmware_bad_frames_ = a.hil_frames_dropped;
  if (lock_step) {
    drain_host_link(a.host_tx_bytes, opt_.timeout_s + 5.0);
  } else {
    // Whatever has arrived.
    std::uint8_t b[4096];
    for (ssize_t r = ::read(target_->host_fd(), b, sizeof b); r > 0; r = ::read(target_->host_fd(), b, sizeof b))
      take_host_bytes(b, static_cast<std::size_t>(r));
  }

  const bool enabled = (a.flags & p::kHilEnabled) != 0;
  for (std::size_t i = 0; i < 3; ++i) {
    st_.x_a(static_cast<Eigen::Index>(i)) = static_cast<double>(a.x_m[i]);
    st_.duty[i] = enabled ? std::clamp(static_cast<double>(a.duty[i]), -1.0, 1.0) : 0.0;
  }
  brake_ = (a.flags & p::kHilBrake) != 0;
  st_.mode = static_cast<vf::Mode>(a.mode);
  st_.target_reached = st_.target_reached || (a.flags & p::kHilReached) != 0;
  st_.fine_engaged = is_fine_positioning(st_.mode);
  st_.task_segment = a.task_segment;
  st_.faults = a.faults;
  ++tick_;
  return st_;
}

std::string HilController::telemetry_sha256() {
  Sha256 copy = tx_hash_;
  return copy.hex();
}

}  // namespace vfsim::world
