// vftrack end to end over a pty: the test plays the controller. It
// sends Telemetry with a tool position over a pty master; vftrack, a separate
// process on the slave, answers with a TrackerMeasurement that must decode to
// the path point nearest the tool and the path's tangent there.
#include "link.hpp"

#include <CppUTest/TestHarness.h>

#include <csignal>
#include <chrono>
#include <cmath>
#include <string>
#include <cstdlib>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace {

using namespace vf::protocol;

// The vftrack child; killed and reaped on every way out of the test.
class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    int out[2] = {-1, -1};
    int in[2] = {-1, -1};
    if (::pipe(out) != 0 || ::pipe(in) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      ::dup2(in[0], STDIN_FILENO);
      ::close(out[0]);
      ::close(out[1]);
      ::close(in[0]);
      ::close(in[1]);
      ::execv(VFTRACK_EXE, argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    ::close(in[0]);
    stdout_ = out[0];
    stdin_ = in[1];
  }
  ~Child() {
    if (stdout_ >= 0) ::close(stdout_);
    if (stdin_ >= 0) ::close(stdin_);
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool started() const { return pid_ > 0; }
  // Writes text to the child's stdin.
  bool write_stdin(const std::string& text) {
    return ::write(stdin_, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  }
  // The first line the child prints, waiting at most timeout_ms ("" if none).
  std::string first_line(int timeout_ms) {
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{stdout_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      char c = 0;
      if (::read(stdout_, &c, 1) != 1) break;
      if (c == '\n') return line;
      line += c;
    }
    return "";
  }
  // The exit status, waiting at most timeout_ms; -1 if still running.
  int wait_exit(int timeout_ms) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
      }
      ::usleep(2000);
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  int stdout_ = -1;
  int stdin_ = -1;
  bool reaped_ = false;
};

// vftrack in --lock-step on a pty it made, and the test's end of it.
struct LockStep {
  explicit LockStep(std::vector<std::string> extra) : child(args(std::move(extra))) {
    const std::string announced = child.first_line(3000);
    if (announced.rfind("link: ", 0) == 0) opened = link.open(announced.substr(6), 115200);
  }
  static std::vector<std::string> args(std::vector<std::string> extra) {
    std::vector<std::string> a{"vftrack", "pty", "--path", "line:0,0,0.01,0", "--no-noise", "--latency-s", "0",
                               "--lock-step", "--idle-timeout-ms", "4000", "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  // Sends t and collects the answers that come within `wait_ms` of the first.
  std::vector<vflink::Frame> exchange(const Telemetry& t, int wait_ms = 2000) {
    std::vector<vflink::Frame> answer;
    if (!link.send(t)) return answer;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
    while (answer.empty() && std::chrono::steady_clock::now() < deadline) answer = link.receive(100);
    // Anything more within a short while is a second answer, which the protocol forbids.
    for (const vflink::Frame& f : link.receive(30)) answer.push_back(f);
    return answer;
  }
  Child child;
  vflink::Link link;
  bool opened = false;
};

Telemetry telemetry_at(std::uint32_t tick, std::uint64_t time_us) {
  Telemetry t;
  t.tick = tick;
  t.time_us = time_us;
  t.x_m[0] = 0.002F;
  t.x_m[1] = 0.001F;
  return t;
}

bool is_nothing(const vflink::Frame& f, std::uint16_t sequence) {
  Ack a;
  return f.as(a) && a.acked_id == static_cast<std::uint8_t>(MessageId::Telemetry) && a.acked_sequence == sequence;
}

}  // namespace

TEST_GROUP(Vftrack){};

TEST(Vftrack, testThatVftrackAnswersTelemetryWithThePathPointAndTangentOverAPty) {
  vflink::Link link;
  CHECK_TEXT(link.open("pty", 115200), link.error().c_str());
  // A diagonal line: the tool at (6, 2) mm is nearest to (4, 4) mm on it.
  Child child({"vftrack", link.peer(), "--path", "line:0,0,0.01,0.01", "--no-noise", "--latency-s", "0",
               "--frames", "1", "--idle-timeout-ms", "4000", "--quiet"});
  CHECK(child.started());

  TrackerMeasurement got;
  bool have = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(4);
  std::uint32_t tick = 0;
  // Telemetry every 50 ms until the answer comes (vftrack may still be
  // opening its end of the pty when the first one is sent).
  while (!have && std::chrono::steady_clock::now() < deadline) {
    Telemetry t;
    t.tick = ++tick;
    t.time_us = 1000000ULL + 10000ULL * tick;
    t.x_m[0] = 0.006F;
    t.x_m[1] = 0.002F;
    CHECK(link.send(t));
    for (const vflink::Frame& f : link.receive(50))
      if (f.as(got)) have = true;
  }
  CHECK_TEXT(have, "no TrackerMeasurement from vftrack within 4 s");
  LONGS_EQUAL(static_cast<int>(MeasurementFrame::Base), got.frame);
  LONGS_EQUAL(0, got.flags);
  DOUBLES_EQUAL(0.004, static_cast<double>(got.point[0]), 1e-6);
  DOUBLES_EQUAL(0.004, static_cast<double>(got.point[1]), 1e-6);
  DOUBLES_EQUAL(0.0, static_cast<double>(got.point[2]), 1e-9);
  DOUBLES_EQUAL(std::sqrt(0.5), static_cast<double>(got.tangent[0]), 1e-5);
  DOUBLES_EQUAL(std::sqrt(0.5), static_cast<double>(got.tangent[1]), 1e-5);
  // --frames 1: it stops by itself after its one measurement.
  LONGS_EQUAL(0, child.wait_exit(3000));
}

TEST(Vftrack, testThatVftrackRejectsABadPathSpecWithExitCode2) {
  vflink::Link link;
  CHECK_TEXT(link.open("pty", 115200), link.error().c_str());
  Child child({"vftrack", link.peer(), "--path", "line:0,0,zero,1", "--quiet"});
  CHECK(child.started());
  LONGS_EQUAL(2, child.wait_exit(3000));
}

TEST(Vftrack, testThatVftrackReplaysAMeasurementLogFrameForFrame) {
  char csv[] = "/tmp/vftrack_replay_XXXXXX";
  const int fd = ::mkstemp(csv);
  CHECK(fd >= 0);
  const std::string text =
      "capture_time_s,sequence,frame,point_x,point_y,point_z,tangent_x,tangent_y,tangent_z,half_width\n"
      "# a comment line\n"
      "0.000,7,base,0.001,0.002,0,1,0,0,\n"
      "0.033,8,pixels,12.5,-3,0,0,1,0,4\n";
  CHECK(::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  ::close(fd);
  vflink::Link link;
  CHECK_TEXT(link.open("pty", 115200), link.error().c_str());
  Child child({"vftrack", link.peer(), "--replay", csv, "--speed", "0", "--quiet"});
  std::vector<TrackerMeasurement> got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(4);
  while (got.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    for (const vflink::Frame& f : link.receive(50)) {
      TrackerMeasurement m;
      if (f.as(m)) got.push_back(m);
    }
  }
  ::unlink(csv);
  LONGS_EQUAL(2, got.size());
  LONGS_EQUAL(7, got[0].sequence);
  LONGS_EQUAL(static_cast<int>(MeasurementFrame::Base), got[0].frame);
  LONGS_EQUAL(0, got[0].flags);
  DOUBLES_EQUAL(0.002, static_cast<double>(got[0].point[1]), 1e-9);
  LONGS_EQUAL(8, got[1].sequence);
  LONGS_EQUAL(33000, static_cast<long>(got[1].capture_time_us));
  LONGS_EQUAL(static_cast<int>(MeasurementFrame::Pixels), got[1].frame);
  LONGS_EQUAL(kHasHalfWidth, got[1].flags);
  DOUBLES_EQUAL(12.5, static_cast<double>(got[1].point[0]), 1e-6);
  DOUBLES_EQUAL(4.0, static_cast<double>(got[1].half_width), 1e-6);
  LONGS_EQUAL(0, child.wait_exit(3000));
}

TEST(Vftrack, testThatVftrackInLockStepAnswersEveryTelemetryWithExactlyOneFrame) {
  // vftrack makes the pty and prints its slave; the test opens that, so
  // nothing it sends can be lost to vftrack opening (and flushing) its end.
  Child child({"vftrack", "pty", "--path", "line:0,0,0.01,0", "--no-noise", "--latency-s", "0", "--lock-step",
               "--idle-timeout-ms", "4000", "--quiet"});
  const std::string announced = child.first_line(3000);
  CHECK_TEXT(announced.rfind("link: ", 0) == 0, ("vftrack printed '" + announced + "'").c_str());
  vflink::Link link;
  CHECK_TEXT(link.open(announced.substr(6), 115200), link.error().c_str());
  // 10 ms telemetry over 0.1 s of a 30 Hz camera: 3 captures (4 only if the
  // seeded first capture phase is exactly 0), each answered once.
  int measurements = 0, nothing = 0;
  for (std::uint32_t k = 0; k <= 10; ++k) {
    Telemetry t;
    t.tick = k;
    t.time_us = 10000ULL * k;
    t.x_m[0] = 0.002F;
    t.x_m[1] = 0.001F;
    CHECK(link.send(t));
    std::vector<vflink::Frame> answer;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (answer.empty() && std::chrono::steady_clock::now() < deadline) answer = link.receive(100);
    LONGS_EQUAL_TEXT(1, answer.size(), "lock-step: not exactly one answer to a Telemetry");
    TrackerMeasurement m;
    Ack a;
    if (answer[0].as(m)) {
      ++measurements;
      DOUBLES_EQUAL(0.002, static_cast<double>(m.point[0]), 1e-6);
      DOUBLES_EQUAL(0.0, static_cast<double>(m.point[1]), 1e-6);
      DOUBLES_EQUAL(1.0, static_cast<double>(m.tangent[0]), 1e-6);
    } else {
      CHECK_TEXT(answer[0].as(a), "lock-step: the answer is neither a measurement nor an Ack");
      LONGS_EQUAL(static_cast<int>(MessageId::Telemetry), a.acked_id);
      ++nothing;
    }
  }
  CHECK(measurements >= 3 && measurements <= 4);
  LONGS_EQUAL(11, measurements + nothing);
}

TEST(Vftrack, testThatAHugeTelemetryTimeIsAnsweredAtOnceAndVftrackGoesOnMeasuring) {
  LockStep v({});
  CHECK_TEXT(v.opened, "vftrack did not announce its pty");
  // 10 ms steps, then a jump to 1e12 s (and to the largest time there is),
  // then 10 ms steps again: every Telemetry is answered once, quickly, and
  // the camera measures again after the jump.
  std::uint32_t tick = 0;
  int measurements_after = 0;
  std::uint64_t time_us = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < 40; ++k) {
    if (k == 10) time_us = 1000000000000ULL * 1000000ULL;  // 1e12 s
    else if (k == 11) time_us = ~0ULL;
    else if (k == 12) time_us = 5000ULL;  // back to the start: a controller restart
    else time_us += 10000;
    const Telemetry t = telemetry_at(++tick, time_us);
    const std::vector<vflink::Frame> answer = v.exchange(t);
    LONGS_EQUAL_TEXT(1, answer.size(), ("not exactly one answer to Telemetry " + std::to_string(k)).c_str());
    TrackerMeasurement m;
    if (k > 12 && answer[0].as(m)) {
      ++measurements_after;
      // Its capture time is on the controller's clock, after the restart at 5 ms.
      CHECK(m.capture_time_us >= 5000 && m.capture_time_us <= time_us);
    }
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK_TEXT(wall_s < 10, "the exchanges took too long");
  // 27 steps of 10 ms after the restart at a 30 Hz camera: 8 or 9 frames.
  CHECK_TEXT(measurements_after >= 7, ("only " + std::to_string(measurements_after) + " measurements").c_str());
}

TEST(Vftrack, testThatATelemetryWithANonFinitePositionGetsExactlyOneAnswerNothing) {
  LockStep v({});
  CHECK_TEXT(v.opened, "vftrack did not announce its pty");
  for (std::uint32_t tick = 1; tick <= 6; ++tick) {
    const int k = static_cast<int>(tick) - 1;
    Telemetry t = telemetry_at(tick, 10000ULL * tick);
    if (k % 2 == 1) t.x_m[1] = std::nanf("");
    const std::uint16_t seq = v.link.next_sequence();
    const std::vector<vflink::Frame> answer = v.exchange(t);
    LONGS_EQUAL_TEXT(1, answer.size(), "not exactly one answer to a Telemetry");
    if (k % 2 == 1) CHECK_TEXT(is_nothing(answer[0], seq), "a NaN position was not answered with 'nothing'");
  }
}

TEST(Vftrack, testThatAWorldStdinLineWithAHugeTimeOrBadNumbersGetsOneAnswerEach) {
  LockStep v({"--world-stdin"});
  CHECK_TEXT(v.opened, "vftrack did not announce its pty");
  const char* lines[] = {
      "1 0.01 0.002 0.001 0\n",  "2 1e300 0.002 0.001 0\n", "3 nan 0.002 0.001 0\n", "4 0.02 0.002 0.001 0 7\n",
      "5 0.03 0.002 abc 0\n",    "6 0.04 0.002 0.001 0\n",  "-7 0.05 0 0 0\n",
  };
  const std::uint32_t ticks[] = {1, 2, 3, 4, 5, 6, 7};
  for (std::size_t k = 0; k < 7; ++k) {
    CHECK(v.child.write_stdin(lines[k]));
    const std::uint16_t seq = v.link.next_sequence();
    const std::vector<vflink::Frame> answer = v.exchange(telemetry_at(ticks[k], 10000ULL * ticks[k]));
    LONGS_EQUAL_TEXT(1, answer.size(), (std::string("not exactly one answer after ") + lines[k]).c_str());
    if (k >= 2 && k != 5) CHECK_TEXT(is_nothing(answer[0], seq), (std::string("a measurement for ") + lines[k]).c_str());
  }
}

TEST(Vftrack, testThatUsageErrorsExitWith2) {
  const std::vector<std::vector<std::string>> bad = {
      {"vftrack", "pty", "--path", "line:0,0,1,0", "--bogus"},
      {"vftrack", "pty", "--path", "line:0,0,1,0", "--frame-rate-hz", "nan"},
      {"vftrack", "pty", "--path", "line:0,0,1,0", "--latency-s", "1e400"},
      {"vftrack", "pty", "--path", "line:0,0,1,0", "--frames", "5x"},
      {"vftrack", "pty", "--path", "line:0,0,1,0", "--world-stdin"},
      {"vftrack", "pty"},
  };
  for (const std::vector<std::string>& args : bad) {
    Child child(args);
    CHECK(child.started());
    LONGS_EQUAL_TEXT(2, child.wait_exit(3000), (args.back() + ": not exit code 2").c_str());
  }
}
