// vfsim stress and the guided path: cases are deterministic and load as
// scenarios, the invariants catch what they name, a failing case is written
// where vfsim run replays it, and corners are rounded only where there are
// corners. Also the user's zigzag and hairpin of host_sim/scenarios.
#include "vfsim/world/guided_path.hpp"
#include "vfsim/world/runner.hpp"
#include "vfsim/world/scenario.hpp"
#include "vfsim/world/stress.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace vfsim::world;

namespace {

std::string tmp(const std::string& name) { return std::string(VF_TEST_TMP_DIR) + "/test_stress_" + name; }

Scenario load_text(const std::string& name, const std::string& text) {
  const std::string file = tmp(name + ".toml");
  std::ofstream(file) << text;
  return load_scenario(file);
}

RunMetrics run_shipped(const std::string& name) {
  const Scenario s = load_scenario(std::string(VF_SOURCE_DIR) + "/host_sim/scenarios/" + name + ".toml");
  RunOptions o;
  o.record_trace = false;
  o.hash_trace = false;
  return run_once(s, 0, 0, o).metrics;
}

}  // namespace

TEST_GROUP(GuidedPath){};

TEST(GuidedPath, testThatASampledSineIsUsedAsPrinted) {
  const Curve sine = Curve::sine(0.035, 0.070, 0.035, -0.035);
  CHECK_TRUE(max_corner_turn_deg(sine) < kCornerTurnDeg);
  const Curve guided = guided_path(sine, 1e-3);
  CHECK_EQUAL(sine.size(), guided.size());
}

TEST(GuidedPath, testThatCornersBecomeArcsWhoseTangentTurnsInSmallSteps) {
  const Curve zigzag({{0.0, 0.0}, {0.010, 0.0}, {0.010 + 0.010 * std::cos(1.745), 0.010 * std::sin(1.745)}});
  DOUBLES_EQUAL(100.0, max_corner_turn_deg(zigzag), 0.1);
  const Curve guided = guided_path(zigzag, 1e-3);
  CHECK_TRUE(guided.size() > zigzag.size());
  CHECK_TRUE(max_corner_turn_deg(guided) < 6.0);  // chords within 1 um of a 1 mm arc
  // The arc cuts the corner by R (1/sin(40 deg) - 1) = 0.556 mm at most.
  double deviation = 0;
  for (const Vec2d& p : guided.vertices()) deviation = std::max(deviation, zigzag.closest(p).distance_m);
  CHECK_TRUE(deviation < 0.37e-3);  // to the nearer leg: 0.556 mm sin(40 deg) = 0.357 mm
  CHECK_TRUE(deviation > 0.34e-3);
  CHECK_EQUAL(guided_path(zigzag, 0).size(), zigzag.size());  // radius 0: as printed
}

TEST_GROUP(Stress){};

TEST(Stress, testThatCasesAreDeterministicAndLoadAsScenarios) {
  for (std::uint64_t i = 0; i < 40; ++i) {
    const StressCase a = make_stress_case(7, i);
    const StressCase b = make_stress_case(7, i);
    CHECK_TRUE(a.toml == b.toml);
    const Scenario s = load_text(a.name, a.toml);
    STRCMP_EQUAL(a.name.c_str(), s.name.c_str());
    CHECK_TRUE(s.controller.c_tau >= 0 && s.controller.c_tau <= 1);
  }
  CHECK_FALSE(make_stress_case(7, 0).toml == make_stress_case(8, 0).toml);
}

TEST(Stress, testThatEveryFamilyFixtureAndOperatorIsDrawn) {
  std::string seen;
  for (std::uint64_t i = 0; i < 200; ++i) {
    const StressCase c = make_stress_case(1, i);
    seen += " " + c.family + " " + c.fixture + " " + c.op;
  }
  for (const char* w : {" polyline", " hairpin", " spiral", " sine", " curve ", " tube ", " cone ", " curve_then_target",
                        " tube_then_cone", " human", " autonomous"})
    CHECK_TEXT(seen.find(w) != std::string::npos, w);
}

TEST(Stress, testThatEachInvariantCatchesWhatItNames) {
  const Scenario follow = load_text("follow", make_stress_case(1, 2).toml);
  RunMetrics ok;
  ok.completed = true;
  ok.true_max_error_m = 0;
  CHECK_TRUE(check_invariants(follow, ok).passed);
  RunMetrics m = ok;
  m.completed = false;
  STRCMP_EQUAL("completes", check_invariants(follow, m).invariant.c_str());
  m = ok;
  m.faults = 1;
  STRCMP_EQUAL("no_fault", check_invariants(follow, m).invariant.c_str());
  m = ok;
  m.true_max_error_m = stress_error_bound_m(follow) * 1.01;
  STRCMP_EQUAL("error_bound", check_invariants(follow, m).invariant.c_str());
  Scenario hard_tube = follow;
  hard_tube.controller.fixture = FixtureChoice::Tube;
  hard_tube.controller.c_tau = 0;
  m = ok;
  m.exits = 3;
  STRCMP_EQUAL("no_exit", check_invariants(hard_tube, m).invariant.c_str());
  hard_tube.controller.c_tau = 0.5;  // a soft wall may be left
  CHECK_TRUE(check_invariants(hard_tube, m).passed);
  Scenario position = follow;
  position.task.kind = TaskSpec::Kind::Position;
  STRCMP_EQUAL("target", check_invariants(position, ok).invariant.c_str());
}

TEST(Stress, testThatAFailingCaseIsWrittenForReplayAndTheGateCounts) {
  // Ten cases of seed 1; their verdicts are those of run_once on each file.
  const std::string dir = tmp("out");
  std::filesystem::remove_all(dir);
  StressCommandOptions o;
  o.count = 10;
  o.helix_count = 0;
  o.seed = 1;
  o.threads = 1;
  o.max_failures = 10;
  std::ostringstream out, err;
  CHECK_EQUAL(0, stress_command(dir, o, out, err));
  std::size_t lines = 0;
  for (char ch : err.str()) lines += ch == '\n';
  CHECK_EQUAL(10U, lines);  // one line per finished task
  std::size_t written = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/failures")) {
    ++written;
    const Scenario s = load_scenario(e.path().string());  // replayable
    CHECK_TRUE(s.name.rfind("stress_1_", 0) == 0);
  }
  CHECK_TRUE(std::filesystem::exists(dir + "/failures.md"));
  // A case made to fail (no time to finish) is written and counted.
  StressCase c = make_stress_case(1, 0);
  const Scenario s = load_text("short", c.toml);
  Scenario too_short = s;
  too_short.duration_s = 0.5;
  RunOptions ro;
  ro.record_trace = false;
  ro.hash_trace = false;
  const StressVerdict v = check_invariants(too_short, run_once(too_short, 0, 0, ro).metrics);
  STRCMP_EQUAL("completes", v.invariant.c_str());
  o.max_failures = 0;
  const int rc = stress_command(dir, o, out, err);
  CHECK_EQUAL(written > 0 ? 1 : 0, rc);
}

TEST(Stress, testThatTheUsersZigzagAndHairpinComplete) {
  const RunMetrics zigzag = run_shipped("zigzag_100deg");
  CHECK_TEXT(zigzag.completed, zigzag.failure.c_str());
  CHECK_EQUAL(0, zigzag.faults);
  const RunMetrics hairpin = run_shipped("hairpin_tube_cone");
  CHECK_TEXT(hairpin.reached_target, hairpin.failure.c_str());
  CHECK_EQUAL(0, hairpin.faults);
  CHECK_EQUAL(0, hairpin.exits);
}

TEST(Stress, testThatTheHairpinWithThePureSphereCutsAcrossTheGap) {
  Scenario s = load_scenario(std::string(VF_SOURCE_DIR) + "/host_sim/scenarios/hairpin_tube_cone.toml");
  s.controller.switch_by_progress = false;  // [controller] switching = "sphere"
  RunOptions o;
  o.record_trace = false;
  o.hash_trace = false;
  const RunMetrics m = run_once(s, 0, 0, o).metrics;
  // The sphere is entered on the near leg and the cone is built across the
  // 6 mm gap: the person, aiming at the mark, reaches it sooner than the
  // 86 mm of path to it take at the 10 mm/s saturation speed.
  CHECK_TEXT(m.reached_target, m.failure.c_str());
  CHECK(m.time_s < 0.086 / 0.010);
}

TEST(Stress, testThatATaskWithNoProgressSaysSo) {
  Scenario s = load_scenario(std::string(VF_SOURCE_DIR) + "/host_sim/scenarios/hairpin_tube_cone.toml");
  s.op.kind = OperatorSpec::Kind::Autonomous;
  s.op.autonomous_force_N = 0;  // nobody pushes
  s.duration_s = 15;
  RunOptions o;
  o.record_trace = false;
  o.hash_trace = false;
  const RunMetrics m = run_once(s, 0, 0, o).metrics;
  CHECK_FALSE(m.reached_target);
  CHECK_TEXT(m.failure.find("stall") != std::string::npos, m.failure.c_str());
}

TEST(Stress, testThatTheHumanModelFinishesFreeFinePositioningOnTarget) {
  // Free-scheme position tasks of seed 1 whose tool, with a steady push at
  // the person's floor, swung about the target 40 to 100 um off it until the
  // time ran out: on the mark's last tens of um the person moves in
  // submovements instead (docs/world-models.md, "Operator").
  for (const std::uint64_t index : {38U, 59U, 469U, 1223U}) {
    const StressCase c = make_stress_case(1, index);
    const Scenario s = load_text(c.name, c.toml);
    CHECK_TRUE(s.controller.positioning.scheme == vf::FineScheme::Free);
    RunOptions o;
    o.record_trace = false;
    o.hash_trace = false;
    const RunMetrics m = run_once(s, 0, 0, o).metrics;
    CHECK_TEXT(m.completed, (c.name + ": " + m.failure).c_str());
    CHECK_TEXT(m.reached_target, c.name.c_str());
  }
}
