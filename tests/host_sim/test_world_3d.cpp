// The world off the task plane ([robot] planar = false): the 3-D curve
// (closest point, progress, a helix), the scenario reader's 3-D points and
// helix path with its errors, the planar stress draws unchanged by the helix
// family, and closed-loop runs about a helix and up a vertical line.
#include "toml_reader.hpp"
#include "vfsim/world/guided_path.hpp"
#include "vfsim/world/runner.hpp"
#include "vfsim/world/scenario.hpp"
#include "vfsim/world/sha256.hpp"
#include "vfsim/world/stress.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <string>

using namespace vfsim::world;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(VF_TEST_TMP_DIR) + "/world_3d_" + name + ".toml";
  std::ofstream(path) << text;
  return path;
}

// Loads `text`; returns the error message ("" when it loaded).
std::string load_error(const std::string& text) {
  try {
    (void)load_scenario(write_temp("error", text));
  } catch (const vfsim::ConfigError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A non-planar follow task with a tube about `path_table`'s path.
std::string tube_scenario(const std::string& path_table, const std::string& start, const std::string& robot,
                          const std::string& op = "kind = \"autonomous\"\nforce_N = 10.0") {
  return "[scenario]\nname = \"t3d\"\nduration_s = 30\n"   // lines 1-3
         "[path]\n" + path_table +                          // from line 4
         "width_m = 0.003\n[task]\nkind = \"follow\"\nstart_m = " + start +
         "\n[controller]\nfixture = \"tube\"\nc_tau = 0.0\nc = 1.0\ns1 = 0.0008\ns2_s_per_m = 3.0\n"
         "kappa_m_per_s = 0.002\nv_max_m_per_s = 0.010\ntube_radius_m = 0.0015\n[robot]\n" + robot +
         "\n[operator]\n" + op + "\n";
}

const std::string kHelixPath = "kind = \"helix\"\nradius_m = 0.008\npitch_m = 0.006\nturns = 1.0\n";

RunMetrics run_task(const Scenario& s) {
  RunOptions o;
  o.record_trace = false;
  o.hash_trace = false;
  return run_once(s, 0, 0, o).metrics;
}

}  // namespace

TEST_GROUP(Curve3d){};

TEST(Curve3d, testThatTheClosestPointAndProgressAreInSpace) {
  // Along x for 10 mm, then straight up z for 10 mm.
  const Curve c = Curve::spatial({{0, 0, 0}, {0.010, 0, 0}, {0.010, 0, 0.010}});
  CHECK_FALSE(c.planar());
  DOUBLES_EQUAL(0.020, c.length_m(), 1e-15);
  const CurvePoint cp = c.closest3(Vec3d(0.011, 0.0, 0.005));
  DOUBLES_EQUAL(0.001, cp.distance_m, 1e-12);
  DOUBLES_EQUAL(0.015, cp.s_m, 1e-12);
  DOUBLES_EQUAL(0.005, cp.point3.z(), 1e-12);
  DOUBLES_EQUAL(1.0, cp.tangent3.z(), 1e-12);
  // Above the first leg: the distance is the height, which a 2-D view (its
  // projection at z = 0) would not see.
  const CurvePoint above = c.closest3(Vec3d(0.004, 0.0, 0.002));
  DOUBLES_EQUAL(0.002, above.distance_m, 1e-12);
  DOUBLES_EQUAL(0.0, c.closest(Vec2d(0.004, 0.0)).distance_m, 1e-12);
  const Vec3d mid = c.point3_at(0.0125);
  DOUBLES_EQUAL(0.0025, mid.z(), 1e-12);
}

TEST(Curve3d, testThatAPlanarCurveGivesTheSameNumbersIn2dAnd3d) {
  const std::vector<Vec2d> v2{{0.0, 0.0}, {0.01, 0.002}, {0.013, 0.011}, {0.02, 0.0}};
  const Curve a(v2);
  CHECK_TRUE(a.planar());
  for (int i = 0; i < 50; ++i) {
    const Vec2d q(0.0004 * i, 0.006 * std::sin(0.3 * i));
    const CurvePoint p2 = a.closest(q);
    const CurvePoint p3 = a.closest3(Vec3d(q.x(), q.y(), 0.0));
    CHECK_TRUE(p2.distance_m == p3.distance_m && p2.s_m == p3.s_m && p2.point == p3.point3.head<2>());
  }
}

TEST(Curve3d, testThatAHelixHasItsLengthEndsAndRadialDistance) {
  const double r = 0.008, pitch = 0.006, turns = 1.75;
  const Curve h = Curve::helix(r, pitch, turns, Vec2d(0.001, -0.002), 0.003, 0.0);
  CHECK_FALSE(h.planar());
  // Chords a little shorter than the arc: within 1e-6 of its length.
  DOUBLES_EQUAL(std::hypot(2 * kPi * r * turns, pitch * turns), h.length_m(), 1e-6);
  CHECK_TRUE((h.point3_at(0) - Vec3d(0.009, -0.002, 0.003)).norm() < 1e-12);
  CHECK_TRUE((h.point3_at(h.length_m()) - Vec3d(0.001, -0.010, 0.003 + 0.0105)).norm() < 1e-12);
  // 0.5 mm outside the helix, radially, half a turn on: that far, at that progress.
  const double s_half = 0.5 / turns * h.length_m();
  const Vec3d on = h.point3_at(s_half);
  const Vec3d radial = Vec3d(on.x() - 0.001, on.y() + 0.002, 0).normalized();
  const CurvePoint cp = h.closest3(Vec3d(on + 0.0005 * radial));
  DOUBLES_EQUAL(0.0005, cp.distance_m, 1e-6);
  DOUBLES_EQUAL(s_half, cp.s_m, 1e-5);
  // Tracking along it with the hint finds the global answer.
  std::size_t hint = 0;
  for (double s = 0; s < h.length_m(); s += 0.001) {
    const Vec3d q = h.point3_at(s) + Vec3d(0, 0, 0.0007);
    const CurvePoint near = h.closest3_near(q, hint);
    hint = near.segment;
    DOUBLES_EQUAL(h.closest3(q).distance_m, near.distance_m, 1e-12);
  }
  // Smooth: no corner for the rounding to take.
  CHECK_TRUE(max_corner_turn_deg(h) < kCornerTurnDeg);
}

TEST_GROUP(Scenario3d){};

TEST(Scenario3d, testThatThreeNumberPointsAndAHelixLoadOffThePlane) {
  const Scenario s = load_scenario(write_temp(
      "poly", tube_scenario("kind = \"polyline\"\npoints_m = [[0.0, 0.0], [0.01, 0.0, 0.002], [0.01, 0.01, 0.004]]\n",
                            "[0.0, 0.0, 0.0]", "planar = false")));
  CHECK_FALSE(s.robot.planar);
  CHECK_EQUAL(3U, s.path.points_m.size());
  DOUBLES_EQUAL(0.0, s.path.points_m[0].z(), 0);  // two numbers: z = 0
  DOUBLES_EQUAL(0.004, s.path.points_m[2].z(), 1e-9);
  const Scenario h = load_scenario(write_temp("helix", tube_scenario(kHelixPath + "phase_deg = 90\nz_start_m = 0.001\n",
                                                                      "[0.0, 0.008, 0.001]", "planar = false")));
  CHECK_TRUE(h.path.kind == PathSpec::Kind::Helix);
  const Curve c = h.path.build();
  CHECK_TRUE((c.point3_at(0) - Vec3d(0.0, 0.008, 0.001)).norm() < 1e-12);
  DOUBLES_EQUAL(0.007, c.point3_at(c.length_m()).z(), 1e-12);
}

TEST(Scenario3d, testThatLeavingThePlaneWhilePlanarNamesTheFileTheLineAndTheKey) {
  // Line 6 of the file: points_m, whose second point has z = 0.002.
  std::string e = load_error(
      tube_scenario("kind = \"polyline\"\npoints_m = [[0.0, 0.0], [0.01, 0.0, 0.002]]\n", "[0.0, 0.0]", "planar = true"));
  CHECK_TEXT(contains(e, "world_3d_error.toml:6: [path].points_m[1]: z = 0.002") && contains(e, "planar = false"),
             e.c_str());
  e = load_error(tube_scenario(kHelixPath, "[0.008, 0.0]", "mass_kg = 3.0"));  // planar by default
  CHECK_TEXT(contains(e, "world_3d_error.toml:5: [path].kind: a \"helix\"") && contains(e, "planar = false"), e.c_str());
  e = load_error(tube_scenario("kind = \"line\"\nstart_m = [0.0, 0.0]\nend_m = [0.01, 0.0]\n", "[0.0, 0.0, 0.001]",
                               "planar = true"));
  CHECK_TEXT(contains(e, ":11: [task].start_m: z = 0.001"), e.c_str());
  e = load_error(tube_scenario("kind = \"helix\"\nradius_m = 0.008\npitch_m = 0.0\nturns = 1.0\n", "[0.008, 0.0, 0.0]",
                               "planar = false"));
  CHECK_TEXT(contains(e, ":7: [path].pitch_m: must not be 0"), e.c_str());
}

TEST(Scenario3d, testThatThePlanarModelsAreRefusedOffThePlane) {
  const std::string path = kHelixPath;
  std::string e = load_error(tube_scenario(path, "[0.008, 0.0, 0.0]", "planar = false", "kind = \"human\""));
  CHECK_TEXT(contains(e, "[operator].kind: [robot] planar = false") && contains(e, "autonomous"), e.c_str());
  std::string text = tube_scenario(path, "[0.008, 0.0, 0.0]", "planar = false");
  text.replace(text.find("fixture = \"tube\""), std::strlen("fixture = \"tube\""), "fixture = \"curve\"");
  e = load_error(text);
  CHECK_TEXT(contains(e, ":14: [controller].fixture: [robot] planar = false") && contains(e, "path mode"), e.c_str());
}

TEST_GROUP(Stress3d){};

TEST(Stress3d, testThatThePlanarDrawsArePinned) {
  // SHA-256 of the files of planar cases 0-299 of seed 1: a failing case's
  // seed and index name the same task in every run, whichever families
  // are drawn beside it.
  Sha256 h;
  for (std::uint64_t i = 0; i < 300; ++i) {
    const std::string t = make_stress_case(1, i).toml;
    h.update(t.data(), t.size());
  }
  STRCMP_EQUAL("fcb5985a9d5116e13a479e04a49030a77a123f42e1afe71143730f4cafeb6a57", h.hex().c_str());
}

TEST(Stress3d, testThatHelixCasesAreDeterministicNonPlanarAndAutonomous) {
  std::string fixtures;
  for (std::uint64_t i = 0; i < 30; ++i) {
    const StressCase c = make_helix_stress_case(1, i);
    CHECK_TRUE(c.toml == make_helix_stress_case(1, i).toml);
    STRCMP_EQUAL("helix", c.family.c_str());
    const Scenario s = load_scenario(write_temp("case", c.toml));
    CHECK_FALSE(s.robot.planar);
    CHECK_TRUE(s.op.kind == OperatorSpec::Kind::Autonomous);
    CHECK_FALSE(s.path.build().planar());
    fixtures += " " + c.fixture + " ";
  }
  for (const char* f : {" tube ", " cone ", " tube_then_cone "}) CHECK_TEXT(contains(fixtures, f), f);
}

TEST_GROUP(ClosedLoop3d){};

TEST(ClosedLoop3d, testThatTheShippedHelixTaskReachesItsTargetInsideTheTube) {
  const Scenario s = load_scenario(std::string(VF_SOURCE_DIR) + "/host_sim/scenarios/helix_tube.toml");
  const RunMetrics m = run_task(s);
  CHECK_TEXT(m.reached_target, m.failure.c_str());
  CHECK_EQUAL(0, m.faults);
  CHECK_EQUAL(0, m.exits);
  // 101 mm of path at the 10 mm/s saturation at best.
  CHECK_TRUE(m.time_s > 0.0101 / 0.010 * 10 * 0.9);
  CHECK_TRUE(check_invariants(s, m).passed);
}

TEST(ClosedLoop3d, testThatAFollowTaskUpAVerticalLineCompletesByItsProgressInZ) {
  // The path projects onto one point of the task plane: only its 3-D
  // progress can complete it.
  const Scenario s = load_scenario(write_temp(
      "vertical", tube_scenario("kind = \"line\"\nstart_m = [0.0, 0.0, 0.0]\nend_m = [0.0, 0.0, 0.02]\n",
                                "[0.0, 0.0, 0.0]", "planar = false")));
  const RunMetrics m = run_task(s);
  CHECK_TEXT(m.completed, m.failure.c_str());
  CHECK_EQUAL(0, m.exits);
  CHECK_TRUE(m.time_s > 1.9 && m.time_s < 3.0);  // 19.5 mm (to within finish_tolerance_m) at up to 10 mm/s
}

TEST(ClosedLoop3d, testThatAHelixTubeKeepsTheToolInAndExitsCountIn3d) {
  Scenario hard = load_scenario(write_temp("exits", tube_scenario(kHelixPath, "[0.008, 0.0, 0.0]", "planar = false")));
  hard.duration_s = 8;
  const RunMetrics inside = run_task(hard);
  CHECK_TEXT(inside.completed, inside.failure.c_str());
  CHECK_EQUAL(0, inside.exits);
  CHECK_TRUE(check_invariants(hard, inside).passed);
  // Started 2 mm above the helix with no wall (c_tau = 1, isotropic), the
  // tool runs along the helix 0.5 mm outside the 1.5 mm tube the whole way:
  // out of the tube in z, where its x, y projection lies on the helix's
  // circle.
  Scenario above = hard;
  above.task.start_m = Vec3d(0.008, 0.0, 0.002);
  above.controller.c_tau = 1.0;
  const RunMetrics outside = run_task(above);
  CHECK_TEXT(outside.completed, outside.failure.c_str());
  CHECK_TRUE(outside.exits > 4000);
  CHECK_TRUE(outside.true_mean_error_m > 0.0019);
}
