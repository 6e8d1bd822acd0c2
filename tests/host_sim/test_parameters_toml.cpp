// The parameter table (vf/parameters.hpp) through the host's TOML readers:
// for each row a fixture file (every kind where the key applies, and a task
// segment) or a vfsim scenario spells, a value just inside each end of the
// range loads and one just outside is refused, naming the file and the key.
// The core's entry points are walked in test_parameters.cpp.
#include "fixture_toml.hpp"
#include "toml_reader.hpp"
#include "vfsim/world/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <limits>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

using vf::ParamInfo;
using vf::ParamKey;
using vf::ParamType;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Probe {
  std::string text;  // as written in the file
  bool allowed;
};

std::string number(float v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", static_cast<double>(v));
  std::string s = b;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";  // a TOML float
  return s;
}

std::vector<Probe> probes(const ParamInfo& p) {
  std::vector<Probe> out;
  if (p.type == ParamType::Integer) {
    const long lo = static_cast<long>(p.min);
    const long hi = static_cast<long>(p.max);
    return {{std::to_string(lo), true}, {std::to_string(hi), true}, {std::to_string(lo - 1), false},
            {std::to_string(hi + 1), false}};
  }
  out.push_back({number(p.min_open ? std::nextafter(p.min, p.max) : p.min), true});
  out.push_back({number(p.min_open ? p.min : std::nextafter(p.min, -kInf)), false});
  out.push_back({number(p.max_open ? std::nextafter(p.max, p.min) : p.max), true});
  out.push_back({number(p.max_open ? p.max : std::nextafter(p.max, kInf)), false});
  return out;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(VF_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

bool uses_path(const std::string& kind) { return kind == "curve" || kind == "tube"; }

// ---- Fixture files (docs/fixture-format.md) ----

// The lines of `lines` except the one that sets `key`.
std::string without(const std::string& lines, const std::string& key) {
  std::string out;
  for (std::size_t at = 0; at < lines.size();) {
    const std::size_t end = lines.find('\n', at);
    const std::string one = lines.substr(at, end - at + 1);
    if (one.compare(0, key.size() + 3, key + " = ") != 0) out += one;
    at = end + 1;
  }
  return out;
}

// A valid fixture file of `kind` with `key = value` put into the table
// `table` ("admittance", "scaling", "fixture", "positioning" or "segment":
// the second of two task segments of `kind`).
std::string fixture_file(const std::string& kind, const std::string& table, const std::string& key,
                         const std::string& value) {
  const std::string line = key + " = " + value + "\n";
  const auto in = [&](const char* t) { return table == t ? line : std::string(); };
  std::string body = without("c = 0.005\nc_tau = 0.3\n", table == "admittance" ? key : "");
  body = "[admittance]\n" + body + in("admittance") + "[scaling]\n" +
         without("s1 = 1.0\ns2 = 0.0\nkappa = 0.003\nv_max = 0.01\n", table == "scaling" ? key : "") + in("scaling");
  const auto kind_keys = [&](const std::string& probed) {
    std::string keys;
    if (kind == "target") keys = "target = [0.02, 0.0, 0.0]\n";
    if (kind == "curve") keys = "k_d = 300.0\n";
    if (kind == "plane") keys = "k_d = 300.0\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n";
    // A probed radius keeps epsilon = r, a probed epsilon has r = 1 m.
    if (kind == "tube")
      keys = "k_d = 300.0\n" + std::string(probed == "radius" ? "epsilon = " + value + "\n" : "radius = 1.0\n") +
             (probed == "radius" ? "" : "epsilon = 0.0004\n");
    if (kind == "cone")
      keys = "k_d = 300.0\ntarget = [0.02, 0.0, 0.0]\nstart = [0.0, 0.0, 0.0]\nalpha_deg = 8.13\nepsilon = 0.0005\n";
    return without(keys, probed);
  };
  const bool probed_here = table == "fixture" || table == "segment";
  const std::string keys = kind_keys(probed_here ? key : "");
  const std::string points = uses_path(kind) ? "points = [[0.0, 0.0], [0.04, 0.0]]\n" : "";
  if (table == "segment") {
    body += "[fixture]\nkind = \"task\"\n" + points;
    body += "[[task.segment]]\nkind = \"" + kind + "\"\n" + kind_keys("") +
            "switch = \"sphere\"\nswitch_radius = 0.01\nswitch_center = [0.0, 0.0, 0.0]\n";
    body += "[[task.segment]]\nkind = \"" + kind + "\"\n" + keys + line;
    return body;
  }
  body += "[fixture]\nkind = \"" + kind + "\"\n" + keys + points + in("fixture");
  if (table == "positioning") body += "[fixture.positioning]\n" + line;
  return body;
}

struct FixtureKey {
  ParamKey row;
  const char* table;  // where a single fixture has it
  const char* kinds;  // the kinds that have it, space separated
  bool in_segment;    // a task segment has it too
};

constexpr FixtureKey kFixtureKeys[] = {
    {ParamKey::C, "admittance", "none target curve plane tube cone", false},
    {ParamKey::CTau, "admittance", "none target curve plane tube cone", false},
    {ParamKey::S1, "scaling", "none target curve", false},
    {ParamKey::S2, "scaling", "none target curve", false},
    {ParamKey::Kappa, "scaling", "none target curve", false},
    {ParamKey::VMax, "scaling", "none target curve", false},
    {ParamKey::KD, "fixture", "curve plane tube cone", true},
    {ParamKey::Target, "fixture", "target cone", true},
    {ParamKey::PlanePoint, "fixture", "plane", true},
    {ParamKey::PlaneNormal, "fixture", "plane", true},
    {ParamKey::TubeRadius, "fixture", "tube", true},
    {ParamKey::Epsilon, "fixture", "tube cone", true},
    {ParamKey::ShapeN, "fixture", "tube cone", true},
    {ParamKey::ConeStart, "fixture", "cone", true},
    {ParamKey::ConeAlphaDeg, "fixture", "cone", true},
    {ParamKey::SphereRadius, "positioning", "target cone", false},
    {ParamKey::KC, "positioning", "target cone", false},
    {ParamKey::KV, "positioning", "target cone", false},
    {ParamKey::KP, "positioning", "target cone", false},
    {ParamKey::ReferenceSpeed, "positioning", "target cone", false},
    {ParamKey::SlowRadius, "positioning", "target cone", false},
    {ParamKey::SlowFloor, "positioning", "target cone", false},
    {ParamKey::Tolerance, "positioning", "target cone", false},
    {ParamKey::SmoothingSamples, "positioning", "target cone", false},
    {ParamKey::ControlPeriod, "positioning", "target cone", false},
    {ParamKey::BlendSamples, "fixture", "", false},
};

std::string toml_key(const ParamInfo& p) {
  const std::string name = p.name;
  const std::string prefix = "positioning.";
  return name.compare(0, prefix.size(), prefix) == 0 ? name.substr(prefix.size()) : name;
}

std::string value_text(const ParamInfo& p, const std::string& v, ParamKey row) {
  if (p.type != ParamType::Vector) return v;
  // The other coordinates keep a cone's start apart from its target.
  return row == ParamKey::ConeStart ? "[" + v + ", 0.001, 0.0]" : "[" + v + ", 0.0, 0.0]";
}

// "" when the file loads, else the message.
std::string fixture_error(const std::string& text) {
  const std::string path = write_temp("parameters_fixture.toml", text);
  try {
    (void)vfsim::load_fixture_file(path);
  } catch (const vfsim::ConfigError& e) {
    return e.what();
  }
  return "";
}

// ---- Scenarios (docs/scenario-format.md) ----

const char* kScenario = R"([scenario]
name = "t"
[path]
kind = "line"
start_m = [0.0, 0.0]
end_m = [0.01, 0.0]
[task]
kind = "follow"
start_m = [0.0, 0.0]
[operator]
kind = "autonomous"
[controller]
fixture = "curve"
)";

struct ScenarioKey {
  const char* key;
  ParamKey row;
  const char* table = "controller";  // [controller] or the table that holds the key
};

constexpr ScenarioKey kScenarioKeys[] = {
    {"c", ParamKey::C},
    {"c_tau", ParamKey::CTau},
    {"k_d", ParamKey::KD},
    {"s1", ParamKey::S1},
    {"s2_s_per_m", ParamKey::S2},
    {"kappa_m_per_s", ParamKey::Kappa},
    {"v_max_m_per_s", ParamKey::VMax},
    {"tube_radius_m", ParamKey::TubeRadius},
    {"epsilon_m", ParamKey::Epsilon},
    {"shape_n", ParamKey::ShapeN},
    {"cone_alpha_deg", ParamKey::ConeAlphaDeg},
    {"switch_radius_m", ParamKey::SwitchRadius},
    {"vision_timeout_s", ParamKey::VisionTimeoutS},
    {"lateral_accel_m_per_s2", ParamKey::LateralAccel},
    {"curvature_lookahead_m", ParamKey::CurvatureLookahead},
    {"encoder_counts_per_m", ParamKey::CountsPerM, "robot"},
};

bool in_controller(const ScenarioKey& k) { return std::strcmp(k.table, "controller") == 0; }

// The TOML that sets a key (after kScenario, which ends in [controller]).
std::string scenario_line(const ScenarioKey& k, const std::string& value) {
  return (in_controller(k) ? std::string() : std::string("[") + k.table + "]\n") + k.key + " = " + value;
}

std::string scenario_error(const std::string& extra) {
  const std::string path = write_temp("parameters_scenario.toml", kScenario + extra + "\n");
  try {
    (void)vfsim::world::load_scenario(path);
  } catch (const vfsim::ConfigError& e) {
    return e.what();
  }
  return "";
}

// ---- The docs' tables ----

std::string read_doc(const char* name) {
  std::ifstream in(std::string(VF_SOURCE_DIR) + "/docs/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string range_cell(const ParamInfo& p) {
  std::string s = p.type == ParamType::Vector ? std::string("each coordinate in ") + p.range : std::string(p.range);
  if (p.type == ParamType::Integer) s += ", integer";
  if (p.type == ParamType::RealOrInfinity) s += " or infinity";
  return s;
}

// The generated block between the markers of a doc.
std::string block(const std::string& doc) {
  const std::string begin = "<!-- parameter table begin -->\n";
  const std::size_t a = doc.find(begin);
  const std::size_t b = doc.find("<!-- parameter table end -->");
  if (a == std::string::npos || b == std::string::npos || b < a) return "(no markers)";
  return doc.substr(a + begin.size(), b - a - begin.size());
}

// Compares a doc's block with what the table gives; on a difference, writes
// the expected block next to the test (to paste into the doc) and fails.
void check_block(const char* doc, const std::string& expected) {
  const std::string found = block(read_doc(doc));
  if (found == expected) return;
  const std::string path = write_temp(std::string(doc) + ".expected", expected);
  FAIL((std::string("docs/") + doc + ": the parameter table differs from the table; expected block in " + path)
           .c_str());
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string c;
  std::getline(ss, c, '|');
  while (std::getline(ss, c, '|')) {
    c.erase(0, c.find_first_not_of(' '));
    c.erase(c.find_last_not_of(' ') + 1);
    out.push_back(c);
  }
  return out;
}

}  // namespace

TEST_GROUP(ParametersDocs){};

TEST(ParametersDocs, testThatFixtureFormatListsEveryFixtureRowAsTheTableHasIt) {
  std::string expected = "| id | key | unit | range |\n| --- | --- | --- | --- |\n";
  for (std::size_t i = 0; i < vf::param_count(); ++i) {
    const ParamInfo& p = vf::param_at(i);
    const unsigned id = static_cast<unsigned>(p.key);
    const bool fixture = (id >= 1 && id <= 7) || (id >= 32 && id < 64);
    if (!fixture) continue;
    expected += "| " + std::to_string(id) + " | `" + p.name + "` | " + p.unit + " | " + range_cell(p) + " |\n";
  }
  check_block("fixture-format.md", expected);
}

TEST(ParametersDocs, testThatScenarioFormatListsEveryControllerKeyWithItsRow) {
  std::string expected = "| key | row | unit | range |\n| --- | --- | --- | --- |\n";
  for (const ScenarioKey& k : kScenarioKeys) {
    const ParamInfo& p = vf::param_info(k.row);
    const std::string key = in_controller(k) ? std::string(k.key) : std::string("[") + k.table + "] " + k.key;
    expected += "| `" + key + "` | `" + p.name + "` | " + p.unit + " | " + range_cell(p) + " |\n";
  }
  check_block("scenario-format.md", expected);
}

TEST(ParametersDocs, testThatTheProtocolsParamSetTableIsTheTables) {
  const std::string doc = read_doc("protocol.md");
  const std::size_t at = doc.find("| id | name | unit | range | while running |");
  CHECK_TRUE(at != std::string::npos);
  std::stringstream ss(doc.substr(at));
  std::string line;
  std::getline(ss, line);
  std::getline(ss, line);  // | --- |
  std::size_t rows = 0;
  while (std::getline(ss, line) && line.rfind("| ", 0) == 0) {
    const std::vector<std::string> c = cells(line);
    CHECK_TRUE_TEXT(c.size() >= 5, line.c_str());
    const ParamInfo* p = vf::settable_param(static_cast<std::uint8_t>(std::stoi(c[0])));
    CHECK_TRUE_TEXT(p != nullptr, line.c_str());
    STRCMP_EQUAL_TEXT(p->name, c[1].c_str(), line.c_str());
    STRCMP_EQUAL_TEXT(p->unit, c[2].c_str(), line.c_str());
    STRCMP_EQUAL_TEXT(p->range, c[3].c_str(), line.c_str());
    CHECK_EQUAL_TEXT(p->live == vf::Live::Always, c[4] == "yes", line.c_str());
    ++rows;
  }
  std::size_t settable = 0;
  for (std::size_t i = 0; i < vf::param_count(); ++i) settable += vf::param_at(i).live != vf::Live::NotSettable;
  CHECK_EQUAL(settable, rows);
}

TEST_GROUP(ParametersToml){};

TEST(ParametersToml, testThatEveryFixtureFileKeyHasItsRowsRange) {
  std::size_t probed = 0;
  for (const FixtureKey& k : kFixtureKeys) {
    const ParamInfo& p = vf::param_info(k.row);
    std::vector<std::pair<std::string, std::string>> places;  // kind, table
    std::string kinds = k.kinds;
    for (std::size_t at = 0; at < kinds.size();) {
      const std::size_t end = std::min(kinds.find(' ', at), kinds.size());
      const std::string kind = kinds.substr(at, end - at);
      places.emplace_back(kind, k.table);
      if (k.in_segment) places.emplace_back(kind, "segment");
      at = end + 1;
    }
    if (k.row == ParamKey::BlendSamples) places.emplace_back("curve", "fixture_task");
    for (const auto& [kind, table] : places) {
      for (const Probe& probe : probes(p)) {
        const std::string value = value_text(p, probe.text, k.row);
        const std::string text = table == "fixture_task"
                                     ? "[admittance]\nc = 0.005\nc_tau = 0.3\n[fixture]\nkind = \"task\"\n" +
                                           toml_key(p) + " = " + value +
                                           "\npoints = [[0.0, 0.0], [0.04, 0.0]]\n[[task.segment]]\nkind = "
                                           "\"curve\"\nk_d = 300.0\n"
                                     : fixture_file(kind, table, toml_key(p), value);
        const std::string e = fixture_error(text);
        const std::string what = p.name + std::string(" = ") + probe.text + " in " + kind + " " + table + ": " + e;
        if (probe.allowed) {
          CHECK_TRUE_TEXT(e.empty(), what.c_str());
        } else {
          CHECK_TRUE_TEXT(contains(e, "parameters_fixture.toml"), what.c_str());
          CHECK_TRUE_TEXT(contains(e, toml_key(p)), what.c_str());
          CHECK_TRUE_TEXT(contains(e, std::string("out of range ") + p.range), what.c_str());
        }
        ++probed;
      }
    }
  }
  CHECK_TRUE(probed > 150);
}

TEST(ParametersToml, testThatEveryScenarioControllerKeyHasItsRowsRange) {
  for (const ScenarioKey& k : kScenarioKeys) {
    const ParamInfo& p = vf::param_info(k.row);
    for (const Probe& probe : probes(p)) {
      const std::string e = scenario_error(scenario_line(k, probe.text));
      const std::string what = std::string(k.key) + " = " + probe.text + ": " + e;
      if (probe.allowed) {
        CHECK_TRUE_TEXT(e.empty(), what.c_str());
      } else {
        CHECK_TRUE_TEXT(contains(e, "parameters_scenario.toml"), what.c_str());
        CHECK_TRUE_TEXT(contains(e, std::string("[") + k.table + "]." + k.key), what.c_str());
        CHECK_TRUE_TEXT(contains(e, std::string("out of range ") + p.range), what.c_str());
      }
    }
  }
}

TEST(ParametersToml, testThatAHugeAdmittanceGainOrScalingInAScenarioIsRefusedAtLoad) {
  for (const char* key : {"c", "k_d", "s1"}) {
    const std::string e = scenario_error(std::string(key) + " = 1e300");
    CHECK_TRUE_TEXT(contains(e, std::string("[controller].") + key), e.c_str());
    CHECK_TRUE_TEXT(contains(e, "single precision"), e.c_str());
  }
}

TEST(ParametersToml, testThatANumberBeyondSinglePrecisionIsRefusedWhereverItIs) {
  // Not a parameter of the table: the reader refuses it for every key.
  std::string e = scenario_error("[robot]\nmass_kg = 1e39");
  CHECK_TRUE_TEXT(contains(e, "[robot].mass_kg") && contains(e, "single precision"), e.c_str());
  e = scenario_error("target_m = [1e300, 0.0]");
  CHECK_TRUE_TEXT(contains(e, "target_m") && contains(e, "single precision"), e.c_str());
  e = fixture_error("[admittance]\nc = 3.4e38\nc_tau = 0.3\n[fixture]\nkind = \"none\"\n");
  CHECK_TRUE_TEXT(contains(e, "[admittance].c:") && contains(e, "out of range"), e.c_str());
}

TEST(ParametersToml, testThatASweepOfAParameterUsesItsRow) {
  vfsim::world::Scenario s;
  try {
    vfsim::world::apply_sweep(s, "controller.k_d", 1e8, "here");
    FAIL("a k_d of 1e8 was taken");
  } catch (const vfsim::ConfigError& e) {
    CHECK_TRUE_TEXT(contains(e.what(), vf::param_info(ParamKey::KD).problem), e.what());
  }
  vfsim::world::apply_sweep(s, "controller.k_d", 1e7, "here");
  DOUBLES_EQUAL(1e7, s.controller.k_d, 0);
}
