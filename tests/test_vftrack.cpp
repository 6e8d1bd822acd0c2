// vftrack end to end over a pty (issue 5): the test plays the controller. It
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
    if (::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      ::close(out[0]);
      ::close(out[1]);
      ::execv(VFTRACK_EXE, argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    stdout_ = out[0];
  }
  ~Child() {
    if (stdout_ >= 0) ::close(stdout_);
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool started() const { return pid_ > 0; }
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
  bool reaped_ = false;
};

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
