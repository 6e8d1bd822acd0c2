// `vfsim field`, through the function the tool calls, writing the data only
// (OUT ending in .csv): what it draws for a free and a hard fixture, and the
// numbers it refuses.
#include "field_command.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string example(const std::string& name) { return std::string(VF_SOURCE_DIR) + "/host_sim/examples/" + name; }

std::string out_csv(const std::string& name) { return std::string(VF_TEST_TMP_DIR) + "/" + name + ".csv"; }

struct FieldRun {
  int code;
  std::string err;
  std::vector<std::vector<std::string>> rows;  // the grid's data rows
};

FieldRun run_field_csv(const std::string& fixture, const std::string& out, const vfsim::FieldOptions& o) {
  std::remove(out.c_str());
  std::ostringstream err;
  FieldRun r{vfsim::run_field(fixture, out, o, err), err.str(), {}};
  std::ifstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("x,", 0) == 0) continue;
    std::vector<std::string> cells;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    r.rows.push_back(cells);
  }
  return r;
}

vfsim::FieldOptions box_and_push(double x0, double x1, double y0, double y1, double fx, double fy) {
  vfsim::FieldOptions o;
  o.grid = 3;
  o.have_box = true;
  o.box = {x0, x1, y0, y1};
  o.have_push = true;
  o.push = {fx, fy, 0};
  return o;
}

double at(const std::vector<std::string>& row, std::size_t column) { return std::stod(row.at(column)); }

// Columns of the grid: x, y, vx, vy, iso, level, mode, then the ring.
constexpr std::size_t kX = 0, kY = 1, kVx = 2, kVy = 3, kIso = 4;

bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

}  // namespace

TEST_GROUP(FieldCli){};

TEST(FieldCli, testThatAFreeFixtureIsIsotropicAndFollowsThePushEverywhere) {
  // none.toml: c = 0.005 (m/s)/N, c_tau = 1, so v = c f wherever the tool is.
  const FieldRun r = run_field_csv(example("none.toml"), out_csv("field_none"), box_and_push(-0.01, 0.01, -0.02, 0.02, 1.0, 0));
  LONGS_EQUAL(0, r.code);
  LONGS_EQUAL(9, r.rows.size());  // 3 x 3
  for (const auto& row : r.rows) {
    LONGS_EQUAL(7 + 2 * 16, row.size());
    DOUBLES_EQUAL(0.005, at(row, kVx), 1e-6);
    DOUBLES_EQUAL(0.0, at(row, kVy), 1e-9);
    DOUBLES_EQUAL(1.0, at(row, kIso), 1e-5);
  }
  // The grid spans the box, row by row from y_min.
  DOUBLES_EQUAL(-0.01, at(r.rows.front(), kX), 1e-7);
  DOUBLES_EQUAL(-0.02, at(r.rows.front(), kY), 1e-7);
  DOUBLES_EQUAL(0.01, at(r.rows.back(), kX), 1e-7);
  DOUBLES_EQUAL(0.02, at(r.rows.back(), kY), 1e-7);
}

TEST(FieldCli, testThatAHardCurveLetsTheToolMoveAlongThePathOnly) {
  // curve.toml: c_tau = 0; the sine's crest vertex is at (17.5, 35) mm, the
  // grid's centre. The segment before it rises 0.6725 mm over 2.1875 mm.
  const double slope = 0.0006725 / 0.0021875;
  const vfsim::FieldOptions along_x = box_and_push(0.0165, 0.0185, 0.034, 0.036, 1.0, 0);
  const FieldRun r = run_field_csv(example("curve.toml"), out_csv("field_curve"), along_x);
  LONGS_EQUAL(0, r.code);
  LONGS_EQUAL(9, r.rows.size());
  for (const auto& row : r.rows) CHECK(at(row, kIso) < 0.05);  // segments, not circles
  const auto& centre = r.rows[4];
  DOUBLES_EQUAL(0.0175, at(centre, kX), 1e-7);
  DOUBLES_EQUAL(0.035, at(centre, kY), 1e-7);
  CHECK(at(centre, kVx) > 0.004);  // most of the push goes through
  DOUBLES_EQUAL(slope, at(centre, kVy) / at(centre, kVx), 0.005);  // along the segment
  // A push across the path moves the tool only by its part along the path.
  const vfsim::FieldOptions along_y = box_and_push(0.0165, 0.0185, 0.034, 0.036, 0, 1.0);
  const FieldRun across = run_field_csv(example("curve.toml"), out_csv("field_curve_across"), along_y);
  LONGS_EQUAL(0, across.code);
  const auto& c2 = across.rows[4];
  DOUBLES_EQUAL(slope, at(c2, kVy) / at(c2, kVx), 0.005);
  CHECK(std::hypot(at(c2, kVx), at(c2, kVy)) < 0.35 * std::hypot(at(centre, kVx), at(centre, kVy)));
}

TEST(FieldCli, testThatNonFiniteOrOverflowingNumbersAreRefusedWithNothingWritten) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* option;
    vfsim::FieldOptions o;
  };
  std::vector<Case> cases;
  cases.push_back({"--push", box_and_push(-0.01, 0.01, -0.01, 0.01, nan, 0)});
  cases.push_back({"--push", box_and_push(-0.01, 0.01, -0.01, 0.01, 1e39, 0)});  // float overflow
  cases.push_back({"--push", box_and_push(-0.01, 0.01, -0.01, 0.01, 1e30, 0)});  // its squared norm overflows
  cases.push_back({"--push", box_and_push(-0.01, 0.01, -0.01, 0.01, 0, 0)});     // no size for the rings
  cases.push_back({"--box", box_and_push(-0.01, inf, -0.01, 0.01, 1, 0)});
  cases.push_back({"--box", box_and_push(nan, 0.01, -0.01, 0.01, 1, 0)});
  Case z{"--z", box_and_push(-0.01, 0.01, -0.01, 0.01, 1, 0)};
  z.o.z_m = nan;
  cases.push_back(z);
  for (const Case& c : cases) {
    const std::string out = out_csv("field_refused");
    const FieldRun r = run_field_csv(example("none.toml"), out, c.o);
    LONGS_EQUAL(2, r.code);
    CHECK_TEXT(r.err.find(c.option) != std::string::npos, r.err.c_str());
    CHECK_FALSE(file_exists(out));
  }
}
