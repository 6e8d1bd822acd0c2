// The host tools against the runtime over a real byte stream: a socketpair
// carries the protocol between vflink (this thread) and a runtime on the host
// board's drivers (another thread, ticking the eq. (16) stage). A task
// uploaded with vflink runs, and its telemetry comes back decoded.
#include "vf/board/host/board.hpp"
#include "vf/link/runtime.hpp"

#include "input.hpp"
#include "link.hpp"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "vf/board/sim/memory_drivers.hpp"
#include "fakes/fake_watchdog.hpp"
#include "support/runtime_rig.hpp"

#include <CppUTest/TestHarness.h>

namespace hb = vf::board::host;
using namespace vf::protocol;

namespace {

// The device side: the runtime on a socket, its own clock advancing one
// period per tick (so scheduling jitter of the test machine is no overrun).
class DeviceThread {
 public:
  explicit DeviceThread(int fd, std::uint16_t telemetry_decimation = 10) : port_(fd) {
    vf::runtime::ControllerConfig c = hb::default_config();
    c.telemetry_decimation = telemetry_decimation;
    (void)runtime_.configure(c);
    thread_ = std::thread([this] { run(); });
  }
  ~DeviceThread() {
    stop_ = true;
    thread_.join();
  }
  void set_hand_force(const vf::Vec3& f) { hand_x_ = f.x(); }
  vf::Vec3 position() const { return vf::Vec3(x_.load(), 0, 0); }

 private:
  void run() {
    while (!stop_) {
      clock_.advance_us(1000);
      runtime_.tick();
      const bool running = runtime_.controller().state().run_state == vf::runtime::RunState::Running;
      stage_.set_hand_force_n(running ? static_cast<double>(hand_x_.load()) : 0.0, 0.0, 0.0);
      stage_.advance(1e-3);
      x_ = static_cast<float>(stage_.position_m(0));
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }

  hb::PosixSerialPort port_;
  vf::board::sim::SimStage stage_;
  vf::board::sim::SimClock clock_;
  vf_test::FakeWatchdog watchdog_;
  vf::PathBuffer<1024> path_;
  vf::ClosestPointTrackerBuffer<1024> tracker_;
  vf::hal::Devices devices_{stage_.encoders, stage_.force, stage_.motors, port_, clock_, watchdog_};
  vf::runtime::Runtime runtime_{devices_, path_, tracker_};
  std::atomic<bool> stop_{false};
  std::atomic<float> hand_x_{0};
  std::atomic<float> x_{0};
  std::thread thread_;
};

// A socketpair: `link` adopts one end, the other is returned.
int adopt_socketpair(vflink::Link& link) {
  int fds[2] = {-1, -1};
  CHECK_EQUAL(0, socketpair(AF_UNIX, SOCK_STREAM, 0, fds));
  link.adopt(fds[0]);
  return fds[1];
}

Command command_of(CommandCode code) {
  Command c;
  c.command = static_cast<std::uint8_t>(code);
  return c;
}

}  // namespace

TEST_GROUP(Vflink){};

TEST(Vflink, testThatATaskUploadedWithVflinkRunsAndTelemetryComesBackDecoded) {
  vflink::Link link;
  const int device_fd = adopt_socketpair(link);
  // Allocated before the thread starts, so CppUTest's leak check sees it freed.
  auto device = std::make_unique<DeviceThread>(device_fd);

  // A straight path along x, 64 vertices over 63 mm.
  const std::size_t n = 64;
  std::unique_ptr<float[][3]> v(new float[n][3]);
  for (std::size_t i = 0; i < n; ++i) {
    v[i][0] = 0.001F * static_cast<float>(i);
    v[i][1] = 0;
    v[i][2] = 0;
  }
  WireSegment seg;
  seg.kind = static_cast<std::uint8_t>(WireFixtureKind::Curve);
  seg.c_tau = 0.3F;
  seg.k_d = 300;
  TaskPlan plan;
  plan.header.task_id = 3;
  plan.header.segment_count = 1;
  plan.header.vertex_count = static_cast<std::uint16_t>(n);
  plan.header.c = 0.005F;
  plan.segments = &seg;
  plan.vertices = v.get();
  std::string failed;
  const vflink::Answer up = vflink::upload_task(link, plan, 2000, &failed);
  CHECK_TRUE_TEXT(up.ok(), (up.text() + " at " + failed).c_str());

  device->set_hand_force(vf::Vec3(1.0F, 0, 0));  // 1 N along the path: v = c f = 5 mm/s
  Command start;
  start.command = static_cast<std::uint8_t>(CommandCode::Start);
  const vflink::Answer started = link.request(start, 2000);
  CHECK_TRUE_TEXT(started.ok(), started.text().c_str());

  // Telemetry until the robot has moved 1 mm along the path.
  Telemetry last;
  bool running = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    for (const vflink::Frame& f : link.receive(200)) {
      Telemetry t;
      if (!f.as(t)) continue;
      last = t;
      running = running || t.run_state == static_cast<std::uint8_t>(vf::runtime::RunState::Running);
    }
    if (running && last.x_m[0] > 0.001F) break;
  }
  CHECK_TRUE(running);
  CHECK_EQUAL(0U, last.faults);
  CHECK_EQUAL(64U, last.path_vertices);
  CHECK_TRUE(last.x_m[0] > 0.001F);
  // Following the path: the commanded velocity is c f along it, e stays tiny.
  DOUBLES_EQUAL(0.005, static_cast<double>(last.v_cmd_mps[0]), 1e-4);
  CHECK_TRUE(std::fabs(last.error_m[1]) < 1e-6F);
  CHECK_TRUE(last.duty[0] != 0.0F);
  CHECK_EQUAL(0U, link.counters().dropped());
  CHECK_EQUAL(0U, link.sequence_counters().lost);
  const std::string line = vflink::describe(vflink::Frame{static_cast<std::uint8_t>(MessageId::Telemetry), 0, {}});
  CHECK_TRUE(line.find("Telemetry") != std::string::npos);  // an undecodable payload is named, not printed
  device.reset();
}

// The bug this pins: with nothing reading the link for a while, the
// runtime's telemetry fills the socket and its transmit queue, so the Ack of
// the next request is dropped, although the request was applied. The
// request drains the backlog first and resends (same sequence) on a
// time-out, as vflink does; the runtime answers the resend without applying
// it again (the test below).
TEST(Vflink, testThatARequestAfterABacklogOfTelemetryIsAnsweredAsApplied) {
  vflink::Link link;
  const int device_fd = adopt_socketpair(link);
  link.set_resends(2);
  auto device = std::make_unique<DeviceThread>(device_fd, 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // nobody reads: the backlog builds up
  std::vector<vflink::Frame> others;
  const vflink::Answer a = link.request(command_of(CommandCode::Stop), 300, &others);
  CHECK_TEXT(a.ok(), a.text().c_str());
  CHECK_TEXT(others.size() > 100, ("a backlog of only " + std::to_string(others.size()) + " frames").c_str());
  device.reset();
}

// A request with no answer in time is sent again, byte for byte (the same
// sequence), and the answer to the copy counts.
TEST(Vflink, testThatARequestWithoutAnswerIsResentWithTheSameSequence) {
  vflink::Link link;
  const int peer_fd = adopt_socketpair(link);
  link.set_resends(2);
  link.set_next_sequence(40000);
  std::vector<std::uint16_t> seen;  // sequences of the requests the peer got
  std::thread peer([&] {
    vflink::Link p;
    p.adopt(peer_fd);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (seen.size() < 2 && std::chrono::steady_clock::now() < until) {
      for (const vflink::Frame& f : p.receive(100)) {
        seen.push_back(f.sequence);
        if (seen.size() < 2) continue;  // the first copy's answer is "lost"
        Ack a;
        a.acked_id = f.id;
        a.acked_sequence = f.sequence;
        (void)p.send(a);
      }
      if (!p.up()) return;
    }
  });
  const vflink::Answer a = link.request(command_of(CommandCode::Stop), 200);
  peer.join();
  CHECK_TEXT(a.ok(), a.text().c_str());
  LONGS_EQUAL(1, link.resent());
  LONGS_EQUAL(2, seen.size());
  LONGS_EQUAL(40000, seen[0]);
  LONGS_EQUAL(40000, seen[1]);
}

// The firmware's side: a resent request gets its answer again and is not
// applied again. A second Commit would be refused (no upload in progress);
// its resend is Acked like the first, a Commit with a new sequence is not.
TEST(Vflink, testThatTheRuntimeAnswersAResentRequestWithoutApplyingItAgain) {
  vf_test::RuntimeRig rig;
  rig.tick(5);
  float v[2][3] = {{0, 0, 0}, {0.01F, 0, 0}};
  WireSegment seg;
  seg.kind = static_cast<std::uint8_t>(WireFixtureKind::Curve);
  seg.c_tau = 0.3F;
  TaskPlan plan;
  plan.header.task_id = 9;
  plan.header.segment_count = 1;
  plan.header.vertex_count = 2;
  plan.header.c = 0.005F;
  plan.segments = &seg;
  plan.vertices = v;
  const std::size_t parts = task_part_count(plan);
  for (std::size_t k = 0; k < parts; ++k) rig.send(task_part(plan, k));
  rig.tick(2);
  const TaskUpload commit = task_part(plan, parts - 1);
  const vf_test::Bytes resent = vf_test::frame_of(commit, static_cast<std::uint16_t>(rig.host_sequence - 1));
  (void)rig.serial.push_rx(resent.data(), resent.size());
  rig.tick(2);
  rig.send(commit);  // the same Commit as a new request
  rig.tick(2);
  std::vector<std::pair<std::uint16_t, bool>> answers;  // acked sequence, ok
  for (const vf_test::DecodedFrame& f : rig.received()) {
    Ack ack;
    Nack nack;
    if (vf_test::payload_as(f, ack) && ack.acked_id == static_cast<std::uint8_t>(MessageId::TaskUpload))
      answers.emplace_back(ack.acked_sequence, true);
    if (vf_test::payload_as(f, nack) && nack.acked_id == static_cast<std::uint8_t>(MessageId::TaskUpload))
      answers.emplace_back(nack.acked_sequence, false);
  }
  LONGS_EQUAL(parts + 2, answers.size());
  for (std::size_t k = 0; k < parts; ++k) CHECK_TEXT(answers[k].second, ("part " + std::to_string(k)).c_str());
  LONGS_EQUAL(parts - 1, answers[parts].first);
  CHECK_TEXT(answers[parts].second, "the resent Commit was not answered as the first");
  LONGS_EQUAL(parts, answers[parts + 1].first);
  CHECK_FALSE_TEXT(answers[parts + 1].second, "a second Commit was accepted (so a resend could apply twice)");
  LONGS_EQUAL(1, rig.runtime.link().counters().repeats_answered);
}

namespace {

// vflink run as a child process, on a UNIX socket the test listens on, so
// the test sees whether vflink connected (sent anything) at all.
struct VflinkRun {
  int exit_code = -1;
  std::string err;
  bool connected = false;
};

VflinkRun run_vflink(std::vector<std::string> args) {
  static int counter = 0;
  const std::string sock = "/tmp/test_vflink_" + std::to_string(::getpid()) + "_" + std::to_string(++counter);
  const std::string err_file = sock + ".err";
  ::unlink(sock.c_str());
  const int listener = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
  VflinkRun r;
  if (listener < 0 || ::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listener, 1) != 0)
    return r;
  for (std::string& a : args) {
    if (a == "DEVICE") a = "unix:" + sock;
  }
  args.insert(args.begin(), "vflink");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int e = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(e, STDERR_FILENO);
    ::dup2(null, STDOUT_FILENO);
    ::execv(VFLINK_EXE, argv.data());
    ::_exit(127);
  }
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    ::usleep(2000);
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  const int conn = ::accept(listener, nullptr, nullptr);
  r.connected = conn >= 0;
  if (conn >= 0) ::close(conn);
  ::close(listener);
  ::unlink(sock.c_str());
  std::ifstream in(err_file);
  std::stringstream text;
  text << in.rdbuf();
  r.err = text.str();
  ::unlink(err_file.c_str());
  return r;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/test_vflink_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

void check_refused(const VflinkRun& r, const std::string& must_say) {
  LONGS_EQUAL_TEXT(2, r.exit_code, r.err.c_str());
  CHECK_FALSE_TEXT(r.connected, "vflink connected (and could have sent) before refusing");
  CHECK_TEXT(r.err.find(must_say) != std::string::npos, ("the error '" + r.err + "' does not say " + must_say).c_str());
}

}  // namespace

TEST(Vflink, testThatAPathOfMoreVerticesThanTheWireCountsIsRefusedBeforeAnythingIsSent) {
  std::string csv = "x,y,z\n";
  for (int i = 0; i < 65538; ++i) csv += std::to_string(i * 1e-6) + ",0,0\n";
  const std::string file = write_temp("long.csv", csv);
  check_refused(run_vflink({"upload", "DEVICE", "--path", file}), "65538 path vertices");
  ::unlink(file.c_str());
  // The control: a path that fits is sent (vflink connects).
  const std::string ok = write_temp("ok.csv", "x,y,z\n0,0,0\n0.01,0,0\n");
  const VflinkRun sent = run_vflink({"upload", "DEVICE", "--path", ok, "--timeout-ms", "20", "--resends", "0"});
  ::unlink(ok.c_str());
  CHECK_TEXT(sent.connected, sent.err.c_str());
  LONGS_EQUAL(1, sent.exit_code);  // no firmware behind the socket: no answer
}

TEST(Vflink, testThatABadPathCsvRowIsRefusedWithFileLineAndColumn) {
  const std::pair<const char*, const char*> bad[] = {
      {"x,y,z\n0,0,0\n0.001,nan,0\n", ":3: field y: \"nan\" is not finite"},
      {"x,y,z\n0,0,0\n0.001,zero,0\n", ":3: field y: \"zero\" is not a number"},
      {"x,y,z\n0,0,0\n0.001,0,0,7\n", ":3: expected 3 fields, got 4"},
      {"x,y,z\n0,0,1e39\n", ":2: field z: \"1e39\" is not a number"},
      {"0,0,0\n0.001,0,0\n", ":1: wrong header"},
  };
  for (const auto& b : bad) {
    const std::string file = write_temp("bad.csv", b.first);
    check_refused(run_vflink({"upload", "DEVICE", "--path", file}), file + b.second);
    ::unlink(file.c_str());
  }
}

TEST(Vflink, testThatANumericOptionThatIsNotAFiniteFloatIsRefused) {
  const std::vector<std::vector<std::string>> bad = {
      {"upload", "DEVICE", "--kind", "none", "--c", "0.3abc"},
      {"upload", "DEVICE", "--kind", "none", "--c", "nan"},
      {"upload", "DEVICE", "--kind", "none", "--c", "1e39"},
      {"upload", "DEVICE", "--kind", "target", "--target", "0", "inf", "0"},
      {"measure", "DEVICE", "--half-width", "-nan"},
      {"measure", "DEVICE", "--sequence", "4294967296"},
      {"command", "DEVICE", "stop", "--timeout-ms", "10x"},
      {"monitor", "DEVICE", "--count", "-1"},
      {"command", "DEVICE", "stop", "--no-such-option"},
  };
  for (const std::vector<std::string>& args : bad) {
    const VflinkRun r = run_vflink(args);
    LONGS_EQUAL_TEXT(2, r.exit_code, (args.back() + ": " + r.err).c_str());
    CHECK_FALSE_TEXT(r.connected, (args.back() + ": vflink connected before refusing").c_str());
  }
}

TEST(Vflink, testThatTheInputParsersAcceptGoodInputExactly) {
  float v = 0;
  CHECK_EQUAL(std::string(), vflink::parse_finite_float("--c", "+0.005", &v));
  CHECK_EQUAL(0.005F, v);
  CHECK_FALSE(vflink::parse_finite_float("--c", "+-1", &v).empty());
  long long n = 0;
  CHECK_EQUAL(std::string(), vflink::parse_integer("--n", "65535", 0, 65535, &n));
  LONGS_EQUAL(65535, n);
  CHECK_FALSE(vflink::parse_integer("--n", "65536", 0, 65535, &n).empty());
  CHECK_EQUAL(std::string(), vflink::check_task_size(1, 65535));
  CHECK_FALSE(vflink::check_task_size(1, 65536).empty());
  CHECK_FALSE(vflink::check_task_size(0, 2).empty());
  CHECK_FALSE(vflink::check_task_size(kMaxTaskSegments + 1, 2).empty());
  std::istringstream in("x,y,z\n 0.5 ,-1,+2\n\n3,4,5\r\n");
  const std::vector<std::array<float, 3>> path = vflink::read_path_csv(in, "p.csv");
  LONGS_EQUAL(2, path.size());
  CHECK_EQUAL(0.5F, path[0][0]);
  CHECK_EQUAL(5.0F, path[1][2]);
}

// monitor: the backlog from before it started is dropped (and counted), and
// each Telemetry shows its age, so seconds-old frames cannot pass for now.
TEST(Vflink, testThatTheMonitorFlushesTheBacklogAndShowsEachFramesAge) {
  vflink::Link link;
  vflink::Link peer;
  peer.adopt(adopt_socketpair(link));
  for (std::uint32_t k = 0; k < 20; ++k) {
    Telemetry t;
    t.tick = k;
    t.time_us = 1000000ULL + 10000ULL * k;  // 1.00 .. 1.19 s
    CHECK(peer.send(t));
  }
  const vflink::Flushed stale = vflink::flush_stale(link, 20);
  LONGS_EQUAL(20, stale.frames);
  LONGS_EQUAL(20, stale.telemetry);
  LONGS_EQUAL(1000000, static_cast<long>(stale.oldest_us));
  LONGS_EQUAL(1190000, static_cast<long>(stale.newest_us));
  CHECK(link.receive(20).empty());

  vflink::FrameAge age;
  const auto now = std::chrono::steady_clock::now();
  auto frame_at = [](std::uint64_t time_us) {
    Telemetry t;
    t.time_us = time_us;
    std::uint8_t wire[kMaxWireFrame];
    MessageEncoder e;
    const std::size_t n = e.encode(t, wire, sizeof wire);
    FrameDecoder d;
    for (std::size_t i = 0; i + 1 < n; ++i) (void)d.push(wire[i]);
    CHECK(d.push(wire[n - 1]));
    const FrameView& v = d.frame();
    return vflink::Frame{v.id, v.sequence, std::vector<std::uint8_t>(v.payload, v.payload + v.payload_size)};
  };
  CHECK_EQUAL(std::string("age_s=0.000 "), age.observe(frame_at(10000000), now));
  // A frame from 4 s earlier, received 1 s later: 5 s old.
  CHECK_EQUAL(std::string("age_s=5.000 "), age.observe(frame_at(6000000), now + std::chrono::seconds(1)));
  CHECK_EQUAL(std::string(""), age.observe(vflink::Frame{static_cast<std::uint8_t>(MessageId::Ack), 0, {}}, now));
}
