// The host tools against the runtime over a real byte stream: a socketpair
// carries the protocol between vflink (this thread) and a runtime on the host
// board's drivers (another thread, ticking the eq. (16) stage). A task
// uploaded with vflink runs, and its telemetry comes back decoded.
#include "vf/board/host/board.hpp"
#include "vf/runtime/runtime.hpp"

#include "link.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <sys/socket.h>
#include <thread>

#include "fakes/fake_clock.hpp"
#include "fakes/fake_watchdog.hpp"

#include <CppUTest/TestHarness.h>

namespace hb = vf::board::host;
using namespace vf::protocol;

namespace {

// The device side: the runtime on a socket, its own clock advancing one
// period per tick (so scheduling jitter of the test machine is no overrun).
class DeviceThread {
 public:
  explicit DeviceThread(int fd) : port_(fd), stage_(hb::stage_config()) {
    vf::runtime::ControllerConfig c = hb::default_config();
    c.telemetry_decimation = 10;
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
      stage_.set_hand_force(running ? vf::Vec3(hand_x_.load(), 0, 0) : vf::Vec3::Zero());
      stage_.advance();
      x_ = stage_.position_m().x();
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }

  hb::PosixSerialPort port_;
  hb::MassDamperStage stage_;
  vf_test::FakeClock clock_;
  vf_test::FakeWatchdog watchdog_;
  vf::PathBuffer<1024> path_;
  vf::ClosestPointTrackerBuffer<1024> tracker_;
  vf::hal::Devices devices_{stage_, stage_, stage_, port_, clock_, watchdog_};
  vf::runtime::Runtime runtime_{devices_, path_, tracker_};
  std::atomic<bool> stop_{false};
  std::atomic<float> hand_x_{0};
  std::atomic<float> x_{0};
  std::thread thread_;
};

}  // namespace

TEST_GROUP(Vflink){};

TEST(Vflink, testThatATaskUploadedWithVflinkRunsAndTelemetryComesBackDecoded) {
  int fds[2];
  CHECK_EQUAL(0, socketpair(AF_UNIX, SOCK_STREAM, 0, fds));
  vflink::Link link;
  link.adopt(fds[0]);
  // Allocated before the thread starts, so CppUTest's leak check sees it freed.
  auto device = std::make_unique<DeviceThread>(fds[1]);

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
