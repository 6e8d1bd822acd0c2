// `vfsim run --tracker process` (docs/vftrack.md): vftrack as a separate
// process over a pty gives the same run as the in-process tracker (the same
// telemetry and trace hashes and metrics), its frames reach the firmware as
// they came, and no vftrack outlives a run, also when it fails to start.
#include "toml_reader.hpp"
#include "vfsim/world/runner.hpp"
#include "vfsim/world/tracker_process.hpp"

#include <CppUTest/TestHarness.h>

#include <sys/wait.h>

#include <cerrno>
#include <string>

using namespace vfsim::world;

namespace {

Scenario shipped(const std::string& name) {
  return load_scenario(std::string(VF_SOURCE_DIR) + "/host_sim/scenarios/" + name + ".toml");
}

RunOptions with_tracker(const std::string& vftrack) {
  RunOptions o;
  o.record_trace = false;
  o.tracker_vftrack = vftrack;
  return o;
}

// No child of this process is left, running or a zombie.
bool no_children() { return waitpid(-1, nullptr, WNOHANG) == -1 && errno == ECHILD; }

void check_same_run(const Scenario& s) {
  const RunResult in = run_once(s, 0, 0, with_tracker(""));
  const RunResult pr = run_once(s, 0, 0, with_tracker(VFTRACK_EXE));
  STRCMP_EQUAL("", pr.metrics.failure.substr(0, pr.metrics.failure.find("time limit")).c_str());
  CHECK_EQUAL(64u, in.metrics.telemetry_sha256.size());
  STRCMP_EQUAL(in.metrics.telemetry_sha256.c_str(), pr.metrics.telemetry_sha256.c_str());
  STRCMP_EQUAL(in.metrics.trace_sha256.c_str(), pr.metrics.trace_sha256.c_str());
  for (const std::string& name : known_metrics()) {
    const double a = in.metrics.metric(name), b = pr.metrics.metric(name);
    if (a == a || b == b) CHECK_EQUAL(a, b);  // NaN (no such metric) on both sides is equal
  }
  CHECK_EQUAL(in.metrics.completed, pr.metrics.completed);
  CHECK_EQUAL(in.metrics.frames, pr.metrics.frames);
  CHECK_EQUAL(in.metrics.ticks, pr.metrics.ticks);
  CHECK_TRUE(no_children());
}

}  // namespace

TEST_GROUP(TrackerProcess){};

// The acceptance test of the issue: the 1 mm/s baseline, whole.
TEST(TrackerProcess, testThatTheProcessTrackerGivesTheInProcessRunOfTheBaseline) {
  check_same_run(shipped("baseline_macro_1mms"));
}

// A thick path (the tube's edges and half-width) and a human operator.
TEST(TrackerProcess, testThatTheProcessTrackerGivesTheInProcessRunOfTheTube) {
  Scenario s = shipped("tube_fig16");
  s.duration_s = 4;  // vftrack reads only the path, camera and seed from the file
  check_same_run(s);
}

TEST(TrackerProcess, testThatAnExchangeAnswersWithAMeasurementFrameOrNothing) {
  const Scenario s = shipped("baseline_macro_1mms");
  TrackerProcess tracker({VFTRACK_EXE, s.file, 7, 5.0});
  const Vec3d tip(0.035, 0.0, 0.0);  // on the path's start
  int measurements = 0;
  for (std::uint32_t k = 0; k < 300; ++k) {
    const double t = k * 0.001;
    const std::vector<std::uint8_t>& bytes = tracker.exchange(k, t, tip, tip);
    if (bytes.empty()) continue;
    ++measurements;
    vf::protocol::FrameDecoder d;
    bool complete = false;
    for (std::uint8_t b : bytes) complete = d.push(b);
    CHECK_TRUE(complete);  // one whole frame, delimiter last
    vf::protocol::TrackerMeasurement m;
    CHECK_TRUE(vf::protocol::decode_message(d.frame(), m));
    DOUBLES_EQUAL(0.035, static_cast<double>(m.point[0]), 1e-3);
  }
  // 0.3 s of a 30 Hz camera with 60 ms latency: 7 or 8 frames have arrived.
  CHECK_TRUE(measurements >= 7 && measurements <= 8);
  CHECK_EQUAL(300u, tracker.exchanges());
}

TEST(TrackerProcess, testThatAMissingOrWrongVftrackFailsTheRunNamingItAndLeavesNoChild) {
  Scenario s = shipped("baseline_macro_10mms");
  s.duration_s = 1;
  const RunResult missing = run_once(s, 0, 0, with_tracker("/nonexistent/vftrack"));
  CHECK_FALSE(missing.metrics.completed);
  CHECK_TRUE(missing.metrics.failure.find("vftrack (/nonexistent/vftrack)") != std::string::npos);
  CHECK_TRUE(missing.metrics.failure.find("not an executable") != std::string::npos);
  // An executable that is not vftrack: it exits without a link line.
  const RunResult wrong = run_once(s, 0, 0, with_tracker("/bin/true"));
  CHECK_TRUE(wrong.metrics.failure.find("exited before printing its link") != std::string::npos);
  CHECK_TRUE(no_children());
}

TEST(TrackerProcess, testThatScenariosItCannotReproduceAreRefusedWithTheReason) {
  Scenario s = shipped("baseline_macro_10mms");
  STRCMP_EQUAL("", tracker_process_problem(s).c_str());
  s.study.sweep_key = "camera.frame_rate_hz";
  CHECK_TRUE(tracker_process_problem(s).find("sweeps camera.frame_rate_hz") != std::string::npos);
  CHECK_THROWS(vfsim::ConfigError, run_once(s, 0, 0, with_tracker(VFTRACK_EXE)));
}

TEST(TrackerProcess, testThatVftrackIsFoundNextToTheExecutableInTheBuildLayout) {
  const std::string exe = VFTRACK_EXE;
  const std::string host_sim_dir = exe.substr(0, exe.rfind("/vftrack/vftrack"));
  STRCMP_EQUAL(exe.c_str(), find_vftrack_next_to(host_sim_dir + "/vfsim").c_str());
  STRCMP_EQUAL("", find_vftrack_next_to("/nonexistent/vfsim").c_str());
}
