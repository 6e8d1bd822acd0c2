#include "vfsim/world/tracker_process.hpp"

#include "vfsim/world/child_process.hpp"

#include "vfsim/world/scenario.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>

namespace vfsim::world {

namespace {

bool executable(const std::string& path) {
  struct stat st {};
  return !path.empty() && stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(path.c_str(), X_OK) == 0;
}

}  // namespace

std::string find_vftrack_next_to(const std::string& exe) {
  const std::size_t slash = exe.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : exe.substr(0, slash);
  for (const std::string& candidate : {dir + "/vftrack", dir + "/vftrack/vftrack"})
    if (executable(candidate)) return candidate;
  return "";
}

std::string find_vftrack() {
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return "";
  exe[n] = '\0';
  return find_vftrack_next_to(exe);
}

std::string tracker_process_problem(const Scenario& s) {
  if (!s.robot.planar) return "[robot] planar = false: vftrack's camera sees only the task plane";
  const std::string& k = s.study.sweep_key;
  if (k.rfind("camera.", 0) == 0 || k.rfind("path.", 0) == 0 || k.rfind("scenario.", 0) == 0)
    return "the study sweeps " + k + ", which vftrack reads from the scenario file unswept";
  return "";
}

TrackerProcess::TrackerProcess(const TrackerProcessOptions& opt) : opt_(opt) {
  if (!executable(opt_.vftrack)) fail("'" + opt_.vftrack + "' is not an executable (give --vftrack PATH)");
  int in_pipe[2] = {-1, -1};
  int out_pipe[2] = {-1, -1};
  if (pipe2(in_pipe, O_CLOEXEC) != 0 || pipe2(out_pipe, O_CLOEXEC) != 0) {
    for (int fd : {in_pipe[0], in_pipe[1], out_pipe[0], out_pipe[1]})
      if (fd >= 0) close(fd);
    fail(std::string("pipe: ") + std::strerror(errno));
  }
  const std::string seed = std::to_string(opt_.seed);
  std::vector<std::string> args = {opt_.vftrack, "pty",    "--scenario", opt_.scenario_file, "--lock-step",
                                   "--world-stdin", "--seed", seed,         "--quiet"};
  try {
    child_.start(args, ChildStdio{in_pipe[0], out_pipe[1], ChildStdio::kInherit});
  } catch (const std::runtime_error& e) {
    for (int fd : {in_pipe[0], in_pipe[1], out_pipe[0], out_pipe[1]}) close(fd);
    fail(e.what());
  }
  close(in_pipe[0]);
  close(out_pipe[1]);
  stdin_fd_ = in_pipe[1];
  stdout_fd_ = out_pipe[0];

  // The link line: "link: /dev/pts/N".
  std::string line;
  const auto t0 = std::chrono::steady_clock::now();
  while (line.empty() || line.back() != '\n') {
    if (!wait_readable(stdout_fd_, t0, opt_.timeout_s))
      fail("no 'link: ' line within " + std::to_string(opt_.timeout_s) + " s");
    char c = 0;
    const ssize_t n = read(stdout_fd_, &c, 1);
    if (n == 0) fail("exited before printing its link (see its message above)");
    if (n < 0 && errno != EINTR && errno != EAGAIN) fail(std::string("reading its output: ") + std::strerror(errno));
    if (n == 1) line.push_back(c);
    if (line.size() > 512) fail("printed no 'link: ' line");
  }
  const std::string prefix = "link: ";
  if (line.rfind(prefix, 0) != 0) fail("printed '" + line.substr(0, line.size() - 1) + "' instead of its link");
  const std::string slave = line.substr(prefix.size(), line.size() - prefix.size() - 1);
  link_fd_ = open(slave.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (link_fd_ < 0) fail("cannot open its link " + slave + ": " + std::strerror(errno));
  // Raw: the bytes of the frames, nothing added or taken by a line discipline.
  termios t{};
  if (tcgetattr(link_fd_, &t) != 0) fail(slave + " is not a tty");
  cfmakeraw(&t);
  if (tcsetattr(link_fd_, TCSANOW, &t) != 0) fail("cannot make " + slave + " raw");
}

TrackerProcess::~TrackerProcess() { stop(); }

void TrackerProcess::stop() {
  for (int* fd : {&stdin_fd_, &stdout_fd_, &link_fd_}) {
    if (*fd >= 0) close(*fd);
    *fd = -1;
  }
  child_.stop(0);  // SIGKILL: vftrack holds nothing worth a clean exit
}

void TrackerProcess::fail(const std::string& what_happened) {
  const bool say_why = interrupted() && what_happened != "interrupted";
  const std::string what = say_why ? "interrupted (" + what_happened + ")" : what_happened;
  stop();
  throw std::runtime_error("--tracker process: vftrack (" + opt_.vftrack + "): " + what);
}

void TrackerProcess::write_all(int fd, const std::string& what, const std::uint8_t* data, std::size_t size) {
  const auto t0 = std::chrono::steady_clock::now();
  while (size > 0) {
    const ssize_t n = write(fd, data, size);
    if (n > 0) {
      data += n;
      size -= static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) fail("cannot write " + what + ": " + std::strerror(errno));
    pollfd p{fd, POLLOUT, 0};
    if (seconds_since(t0) > opt_.timeout_s) fail("takes no " + what + " (" + std::to_string(opt_.timeout_s) + " s)");
    (void)poll(&p, 1, 10);
  }
}

const std::vector<std::uint8_t>& TrackerProcess::exchange(std::uint32_t tick, double t_s, const Vec3d& tip_m,
                                                          const Vec3d& sensed_m) {
  ++exchanges_;
  // The world's part of the request first: vftrack reads it on the Telemetry.
  char world[160];
  const int len = std::snprintf(world, sizeof world, "%u %a %a %a %a\n", static_cast<unsigned>(tick), t_s, tip_m.x(),
                                tip_m.y(), tip_m.z());
  write_all(stdin_fd_, "its world line on stdin", reinterpret_cast<const std::uint8_t*>(world),
            static_cast<std::size_t>(len));
  vf::protocol::Telemetry request;
  request.tick = tick;
  request.time_us = static_cast<std::uint64_t>(std::llround(t_s * 1e6));
  for (int i = 0; i < 3; ++i) request.x_m[i] = static_cast<float>(sensed_m[i]);
  std::uint8_t wire[vf::protocol::kMaxWireFrame];
  const std::size_t n = encoder_.encode(request, wire, sizeof wire);
  const std::uint16_t sequence = static_cast<std::uint16_t>(encoder_.next_sequence() - 1U);
  write_all(link_fd_, "the Telemetry on its link", wire, n);

  // Exactly one answer (docs/vftrack.md, "Lock-step").
  answer_.clear();
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    if (!wait_readable(link_fd_, t0, opt_.timeout_s))
      fail("no answer within " + std::to_string(opt_.timeout_s) + " s to the Telemetry of tick " +
           std::to_string(tick));
    std::uint8_t bytes[256];
    const ssize_t got = read(link_fd_, bytes, sizeof bytes);
    if (got == 0 || (got < 0 && errno == EIO)) fail("closed its link (see its message above)");
    if (got < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      fail(std::string("reading its link: ") + std::strerror(errno));
    }
    for (ssize_t i = 0; i < got; ++i) {
      frame_bytes_.push_back(bytes[i]);
      const bool complete = decoder_.push(bytes[i]);
      if (bytes[i] == vf::protocol::kDelimiter && !complete) {
        frame_bytes_.clear();  // a frame the decoder refused (counted there)
        continue;
      }
      if (!complete) continue;
      const vf::protocol::FrameView& f = decoder_.frame();
      const bool measurement = f.id == static_cast<std::uint8_t>(vf::protocol::MessageId::TrackerMeasurement);
      vf::protocol::Ack ack;
      const bool nothing = vf::protocol::decode_message(f, ack) &&
                           ack.acked_id == static_cast<std::uint8_t>(vf::protocol::MessageId::Telemetry) &&
                           ack.acked_sequence == sequence;
      if (!measurement && !nothing)
        fail("answered tick " + std::to_string(tick) + " with " + vf::protocol::message_name(f.id) +
             ", not a TrackerMeasurement or the Ack of its Telemetry");
      if (measurement) answer_ = frame_bytes_;
      frame_bytes_.clear();
      if (got - i - 1 > 0) fail("sent more than one answer to tick " + std::to_string(tick));
      return answer_;
    }
  }
}

}  // namespace vfsim::world
