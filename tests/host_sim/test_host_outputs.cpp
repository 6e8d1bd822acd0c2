// What the host tools hand a researcher, against known answers: SHA-256
// (Nettle) on the FIPS 180-4 examples, Student's t (Boost.Math) on the
// published quantiles for 14 dof and on pairs worked by hand, the t-tests of
// Tables II and IV in the paper's direction and over completed runs, the one
// results schema of summary.json and results.json (and its documentation),
// full precision, and the progress lines of a long job.
#include "toml_reader.hpp"
#include "vfsim/world/calibration.hpp"
#include "vfsim/world/commands.hpp"
#include "vfsim/world/outputs.hpp"
#include "vfsim/world/progress.hpp"
#include "vfsim/world/sha256.hpp"
#include "vfsim/world/stats.hpp"

#include <nlohmann/json.hpp>

#include "support/text_files.hpp"
#include "support/threaded_test_group.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

// After the standard headers: CppUTest's `new` macro clashes with placement new.
#include <CppUTest/TestHarness.h>

using namespace vfsim::world;
namespace fs = std::filesystem;

namespace {

std::string sha256_hex(const std::string& text) {
  Sha256 h;
  h.update(text.data(), text.size());
  return h.hex();
}

using vf::test::contains;
using vf::test::contains_in_order;
using vf::test::read_file;

// A run of `subject` whose metrics are the given time and error.
RunResult make_run(int subject, double time_s, double error_px, bool completed = true) {
  RunResult r;
  r.subject = subject;
  r.metrics.time_s = time_s;
  r.metrics.mean_error_px = error_px;
  r.metrics.completed = completed;
  return r;
}

ConditionResult condition(double value, const std::vector<RunResult>& runs) {
  ConditionResult c;
  c.value = value;
  c.label = condition_label(value);
  c.runs = runs;
  return c;
}

}  // namespace

TEST_GROUP(Sha256){};

TEST(Sha256, testThatTheFipsExamplesHashToTheirPublishedDigests) {
  // FIPS 180-4 / NIST examples.
  STRCMP_EQUAL("e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855", sha256_hex("").c_str());
  STRCMP_EQUAL("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad", sha256_hex("abc").c_str());
  STRCMP_EQUAL("248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1",
               sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq").c_str());
  STRCMP_EQUAL("cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0",
               sha256_hex(std::string(1000000, 'a')).c_str());
}

TEST(Sha256, testThatACopyReadsTheRunningHashWithoutEndingIt) {
  Sha256 h;
  h.update("ab", 2);
  Sha256 copy = h;
  STRCMP_EQUAL(sha256_hex("ab").c_str(), copy.hex().c_str());
  h.update("c", 1);  // the original goes on from "ab"
  STRCMP_EQUAL(sha256_hex("abc").c_str(), h.hex().c_str());
}

TEST_GROUP(StudentT){};

TEST(StudentT, testThatTheCdfMeetsThePublishedQuantilesFor14Dof) {
  // One-sided critical values of Student's t for 14 degrees of freedom, as
  // printed in the standard tables (three decimals).
  const double quantiles[][2] = {{0.90, 1.345}, {0.95, 1.761}, {0.975, 2.145}, {0.99, 2.624}, {0.995, 2.977}};
  for (const auto& q : quantiles) {
    DOUBLES_EQUAL(q[0], student_t_cdf(q[1], 14), 2e-4);
    DOUBLES_EQUAL(1 - q[0], student_t_cdf(-q[1], 14), 2e-4);
  }
  DOUBLES_EQUAL(0.5, student_t_cdf(0, 14), 1e-15);
  // Table II: t14 = 1.978, p = 0.035 (0.0340 to four places); 2.865, p = 0.007;
  // Table IV: 1.171, p = 0.13.
  DOUBLES_EQUAL(0.0340, 1 - student_t_cdf(1.978, 14), 0.00005);
  DOUBLES_EQUAL(0.0062, 1 - student_t_cdf(2.865, 14), 0.00005);  // printed 0.007
  DOUBLES_EQUAL(0.13, 1 - student_t_cdf(1.171, 14), 0.005);
}

TEST(StudentT, testThatTwoPairsWorkedByHandGiveTheirTAndP) {
  // a = {3, 5}, b = {1, 1}: pooled variance (1*2 + 1*0)/2 = 1, se = 1,
  // t = 3 on 2 dof; for 2 dof P(T > t) = 1/2 - t / (2 sqrt(t^2 + 2)).
  const TTest two = two_sample_t({3, 5}, {1, 1});
  DOUBLES_EQUAL(2, two.dof, 0);
  DOUBLES_EQUAL(3, two.t, 1e-12);
  DOUBLES_EQUAL(0.5 - 3 / (2 * std::sqrt(11.0)), two.p_one_sided, 1e-12);
  // a = {2, 4, 6}, b = {1, 2, 3}: pooled (2*4 + 2*1)/4 = 2.5, se = sqrt(2.5 * 2/3),
  // t = 2 / se = 1.549193; for 4 dof F(t) = 1/2 + 3/8 u (1 - u^2/12), u = t / sqrt(1 + t^2/4)
  // (u^2 = 1.5): p = 1/2 - 3/8 * 1.224745 * 0.875 = 0.098130.
  const TTest four = two_sample_t({2, 4, 6}, {1, 2, 3});
  DOUBLES_EQUAL(4, four.dof, 0);
  DOUBLES_EQUAL(2 / std::sqrt(2.5 * 2 / 3), four.t, 1e-12);
  const double u = four.t / std::sqrt(1 + four.t * four.t / 4);
  DOUBLES_EQUAL(0.5 - 0.375 * u * (1 - u * u / 12), four.p_one_sided, 1e-12);
  DOUBLES_EQUAL(0.098130, four.p_one_sided, 1e-6);
  // Reversed, the same test says b is not lower.
  DOUBLES_EQUAL(1 - four.p_one_sided, two_sample_t({1, 2, 3}, {2, 4, 6}).p_one_sided, 1e-12);
}

TEST(StudentT, testThatTooFewSamplesGiveNoTest) {
  const TTest t = two_sample_t({1}, {1, 2});
  CHECK(std::isnan(t.t));
  CHECK(std::isnan(t.p_one_sided));
}

TEST_GROUP(StudyTTests){};

TEST(StudyTTests, testThatTheConditionThePaperHasLowerIsTheOneTested) {
  // Table IV: the avoidance time is lower at c_tau = 1 than at 0.6 in the paper.
  Scenario s;
  s.study.subjects = 3;
  s.study.sweep_key = "controller.c_tau";
  s.task.kind = TaskSpec::Kind::Avoid;
  PaperRow p06, p1;
  p06.condition = "0.6";
  p06.metrics["avoidance_time_s"] = 11.871;
  p1.condition = "1";
  p1.metrics["avoidance_time_s"] = 9.317;
  s.paper = {p06, p1};
  std::vector<RunResult> r06, r1;
  for (int subj = 0; subj < 3; ++subj) {
    RunResult a = make_run(subj, 30, 1), b = make_run(subj, 30, 2);
    a.metrics.avoidance_time_s = 12 + subj;  // 12, 13, 14
    b.metrics.avoidance_time_s = 9 + subj;   // 9, 10, 11: lower, as in the paper
    r06.push_back(a);
    r1.push_back(b);
  }
  const std::vector<TTestRow> rows = study_ttests(s, {condition(0.6, r06), condition(1, r1)});
  bool found = false;
  for (const TTestRow& t : rows) {
    if (t.metric == "avoidance_time_s") {
      found = true;
      STRCMP_EQUAL("0.6", t.a.c_str());  // "0.6 vs *1*"
      STRCMP_EQUAL("1", t.b.c_str());
      CHECK(t.direction_from_paper);
      CHECK(t.completed_only);
      // Means 13 and 10, sd 1 each: t = 3 / sqrt(2/3) on 4 dof, p by the
      // closed form for 4 dof (as in testThatTwoPairsWorkedByHandGiveTheirTAndP): 0.01066.
      DOUBLES_EQUAL(3 / std::sqrt(2.0 / 3), t.t, 1e-12);
      const double u = t.t / std::sqrt(1 + t.t * t.t / 4);
      DOUBLES_EQUAL(0.5 - 0.375 * u * (1 - u * u / 12), t.p_one_sided, 1e-12);
    }
    if (t.metric == "mean_error_px") {
      // No paper row: the lower sweep value is expected lower ("1 vs *0.6*").
      STRCMP_EQUAL("1", t.a.c_str());
      STRCMP_EQUAL("0.6", t.b.c_str());
      CHECK_FALSE(t.direction_from_paper);
      CHECK(t.t > 0);
    }
  }
  CHECK(found);
}

TEST(StudyTTests, testThatTimesUseCompletedRunsOnly) {
  Scenario s;
  s.study.subjects = 2;
  s.study.sweep_key = "controller.c_tau";
  // c_tau = 0: subject 1's second run hit the 90 s cap and is left out of the time.
  const ConditionResult c0 = condition(0, {make_run(0, 10, 1), make_run(0, 12, 1), make_run(1, 11, 1), make_run(1, 90, 1, false)});
  const ConditionResult c1 = condition(1, {make_run(0, 20, 3), make_run(0, 22, 3), make_run(1, 21, 3), make_run(1, 23, 3)});
  for (const TTestRow& t : study_ttests(s, {c0, c1}))
    if (t.metric == "time_s") {
      // Subjects' averages: c_tau = 0 {11, 11}, c_tau = 1 {21, 22}: without
      // the capped run, sd 0 and 0.707 -> pooled 0.25, se 0.5, t = 10.5 / 0.5.
      DOUBLES_EQUAL(21.0, t.t, 1e-12);
      CHECK(t.completed_only);
    }
}

namespace {

// A 20 mm line followed by the autonomous operator, the scenario's name and
// time limit given, `more` (TOML tables) appended; no plots.
void write_line_scenario(const std::string& file, const std::string& name, const char* duration_s,
                         const std::string& more) {
  std::ofstream(file) << "[scenario]\nname = \"" << name << "\"\nduration_s = " << duration_s
                      << "\n[path]\nkind = \"line\"\nstart_m = [0.0, 0.0]\nend_m = [0.02, 0.0]\n[task]\n"
                         "kind = \"follow\"\nstart_m = [0.0, 0.0]\n[controller]\nfixture = \"curve\"\n[operator]\n"
                         "kind = \"autonomous\"\n"
                      << more << "[output]\nplots = false\n";
}

// A paper report of DIR/scenarios into DIR/out, no plots.
void paper_report(const std::string& dir, std::ostream& out) {
  PaperCommandOptions o;
  o.scenario_dir = dir + "/scenarios";
  o.plots = false;
  o.progress = false;
  std::ostringstream err;
  LONGS_EQUAL_TEXT(0, paper_command(dir + "/out", o, out, err), err.str().c_str());
}

}  // namespace

// paper_command runs its experiments on worker threads.
TEST_GROUP(ResultsSchema) {
  void setup() override { vf_test::ThreadedAllocations::setup(); }
  void teardown() override { vf_test::ThreadedAllocations::teardown(); }
};

TEST(ResultsSchema, testThatSummaryAndResultsShareTheDocumentedSchemaAtFullPrecision) {
  const std::string dir = std::string(VF_TEST_TMP_DIR) + "/outputs_schema";
  fs::remove_all(dir);
  fs::create_directories(dir + "/scenarios");
  // Two short scenarios: a single run and a study with a sweep.
  write_line_scenario(dir + "/scenarios/single.toml", "single", "0.3", "");
  write_line_scenario(dir + "/scenarios/study.toml", "study", "0.3",
                      "[study]\nsubjects = 2\nsweep = \"controller.c_tau\"\nvalues = [0.0, 1.0]\n[[paper.row]]\n"
                      "condition = \"0\"\nmean_error_px = 0.5\n[[paper.row]]\ncondition = \"1\"\nmean_error_px = \"< 2\"\n");
  std::ostringstream out;
  paper_report(dir, out);
  const nlohmann::json results = nlohmann::json::parse(read_file(dir + "/out/results.json"));
  LONGS_EQUAL(kResultsSchemaVersion, results.at("schema_version").get<int>());
  std::set<std::string> documented;
  {
    // The keys docs/scenario-format.md lists in its "Results schema" section.
    const std::string doc = read_file(std::string(VF_SOURCE_DIR) + "/docs/scenario-format.md");
    const std::size_t from = doc.find("## Results schema");
    CHECK_TEXT(from != std::string::npos, "docs/scenario-format.md has no \"## Results schema\" section");
    const std::string section = doc.substr(from, doc.find("\n## ", from + 1) - from);
    // Every `key` in the first cell of a table row.

    std::istringstream lines(section);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("| `", 0) != 0) continue;
      const std::string cell = line.substr(0, line.find('|', 1));
      for (std::size_t open = cell.find('`'); open != std::string::npos; open = cell.find('`', open)) {
        const std::size_t close = cell.find('`', open + 1);
        if (close == std::string::npos) break;
        documented.insert(cell.substr(open + 1, close - open - 1));
        open = close + 1;
      }
    }
  }
  std::set<std::string> written;
  auto collect = [&](const nlohmann::json& j) {
    for (const auto& [k, v] : j.items()) written.insert(k);
  };
  for (const char* name : {"single", "study"}) {
    const nlohmann::json summary = nlohmann::json::parse(read_file(dir + "/out/" + std::string(name) + "/summary.json"));
    const std::string problem = summary_schema_problem(summary);
    CHECK_TEXT(problem.empty(), problem.c_str());
    CHECK_TEXT(summary == results.at("scenarios").at(name), name);
    collect(summary);
    for (const auto& c : summary.at("conditions")) {
      collect(c);
      for (const auto& r : c.at("run_metrics")) collect(r);
    }
    for (const auto& t : summary.at("ttests")) collect(t);
    for (const auto& p : summary.at("paper")) collect(p);
    collect(summary.at("geometry"));
  }
  for (const std::string& k : written) CHECK_TEXT(documented.count(k) != 0, ("not documented: " + k).c_str());
  // Full precision: the file holds the very double the study computed.
  const nlohmann::json& single = results.at("scenarios").at("single");
  const double mean_m = single.at("conditions").at(0).at("mean").at("mean_error_m").get<double>();
  CHECK(mean_m > 0);
  DOUBLES_EQUAL(single.at("mean_error_m").get<double>(), mean_m, 0);
  const std::string text = read_file(dir + "/out/results.json");
  std::ostringstream exact;
  exact << nlohmann::json(mean_m).dump();
  CHECK_TEXT(exact.str().size() > 10, exact.str().c_str());  // more than six decimals
  // The paper's bound is compared in the report as holds / does not hold.
  const std::string report = read_file(dir + "/out/report.md");
  CHECK_TEXT(contains(report, "| < 2 |"), report.c_str());
  CHECK_TEXT(contains(report, "completed"), report.c_str());
}

// The image camera's runs render on the report's worker threads.
TEST_GROUP(PaperCameras) {
  void setup() override { vf_test::ThreadedAllocations::setup(); }
  void teardown() override { vf_test::ThreadedAllocations::teardown(); }
};

TEST(PaperCameras, testThatThePaperReportRunsARobotOnlyBaselineWithBothCameras) {
  // A short scenario under a baseline's name: vfsim paper runs it with the
  // model and again with rendered frames, and puts both beside the paper.
  const std::string dir = std::string(VF_TEST_TMP_DIR) + "/outputs_cameras";
  fs::remove_all(dir);
  fs::create_directories(dir + "/scenarios");
  write_line_scenario(dir + "/scenarios/baseline.toml", "baseline_macro_10mms", "0.6",
                      "[[paper.row]]\ncondition = \"\"\nmean_error_px = 0.53\n");
  write_line_scenario(dir + "/scenarios/other.toml", "other", "0.3", "");
  std::ostringstream out;
  paper_report(dir, out);
  const nlohmann::json results = nlohmann::json::parse(read_file(dir + "/out/results.json"));
  STRCMP_EQUAL("model", results.at("scenarios").at("baseline_macro_10mms").at("camera").get<std::string>().c_str());
  CHECK_TEXT(results.at("image_camera").contains("baseline_macro_10mms"), "no image run of the baseline");
  const nlohmann::json& image = results.at("image_camera").at("baseline_macro_10mms");
  const std::string problem = summary_schema_problem(image);
  CHECK_TEXT(problem.empty(), problem.c_str());
  STRCMP_EQUAL("image", image.at("camera").get<std::string>().c_str());
  CHECK(image.at("frames").get<int>() > 0);
  CHECK(image.at("mean_error_px").is_number());
  // Only the robot-only baselines run with images.
  LONGS_EQUAL(1, static_cast<long>(results.at("image_camera").size()));
  const std::string report = read_file(dir + "/out/report.md");
  CHECK_TEXT(contains(report, "## The robot-only baselines: paper, camera model and rendered images"), report.c_str());
  CHECK_TEXT(contains(report, "| baseline_macro_10mms | mean_error_px | 0.53 | "), report.c_str());
  CHECK_TEXT(contains(out.str(), "rendered images"), out.str().c_str());
}

TEST(ResultsSchema, testThatAWrongTypeOrAMissingKeyIsNamed) {
  Scenario s;
  s.name = "x";
  StudyResult st;
  ConditionResult c;
  c.runs.push_back(RunResult{});
  for (const std::string& m : known_metrics()) c.mean[m] = 1;
  st.conditions.push_back(c);
  nlohmann::json j = summary_json(s, st);
  STRCMP_EQUAL("", summary_schema_problem(j).c_str());
  j["conditions"][0]["run_metrics"][0]["completed"] = 1;
  STRCMP_EQUAL("$.conditions[0].run_metrics[0].completed: wrong type (number)", summary_schema_problem(j).c_str());
  j.erase("ttests");
  STRCMP_EQUAL("$.ttests: missing", summary_schema_problem(j).c_str());
}

TEST_GROUP(Progress){};

TEST(Progress, testThatANonTerminalGetsOneLinePerItemAndASummaryWithEachPhase) {
  std::ostringstream out;
  Progress p(out, "vfsim paper", false);
  p.phase("scenarios", 2);
  p.done("a", 1.5);
  p.done("b", 12.25, "24 runs");
  p.phase("plots", 1);
  p.done("a", 0.5);
  p.finish("report written");
  const std::string s = out.str();
  CHECK_TEXT(contains(s, "vfsim paper: scenarios [1/2] a 1.50 s\n"), s.c_str());
  CHECK_TEXT(contains(s, "vfsim paper: scenarios [2/2] b 12.2 s (24 runs)\n"), s.c_str());
  CHECK_TEXT(contains(s, "vfsim paper: plots [1/1] a 0.50 s\n"), s.c_str());
  CHECK_TEXT(contains_in_order(s, {"vfsim paper: report written in ", " s (scenarios ", " s, plots ", " s)\n"}) &&
                 s.back() == '\n' && s.find("report written") > s.find("plots [1/1]"),
             s.c_str());
  CHECK(s.find('\r') == std::string::npos);
}

TEST(Progress, testThatATerminalGetsOneBarRedrawnInPlace) {
  std::ostringstream out;
  Progress p(out, "vfsim compare", true);
  p.phase("studies", 4);
  p.done("x", 1);
  p.done("y", 1);
  const std::string s = out.str();
  // 2 of 4: half the 30 cells filled.
  CHECK_TEXT(contains(s, "\rvfsim compare: studies [" + std::string(15, '#') + std::string(15, '.') + "] 2/4"), s.c_str());
  CHECK(s.find('\n') == std::string::npos);  // no new line until the phase ends
}

TEST(Progress, testThatLinesCanBeThinnedButTheLastAlwaysComes) {
  std::ostringstream out;
  Progress p(out, "vfsim run", false);
  p.set_min_line_interval(3600);
  p.phase("runs", 3);
  p.done("r", 1);
  p.done("r", 2);
  p.done("r", 3);
  const std::string s = out.str();
  CHECK_TEXT(contains(s, "[1/3]") && !contains(s, "[2/3]") && contains(s, "[3/3]"), s.c_str());
}

// calibrate_command runs its studies on worker threads.
TEST_GROUP(Scoreboard) {
  void setup() override { vf_test::ThreadedAllocations::setup(); }
  void teardown() override { vf_test::ThreadedAllocations::teardown(); }
};

namespace {
// A study whose conditions have the given means of one metric.
StudyResult study_with(const std::string& metric, const std::vector<std::pair<std::string, double>>& means) {
  StudyResult st;
  for (const auto& [label, x] : means) {
    ConditionResult c;
    c.label = label;
    c.value = label.empty() ? 0.0 : std::stod(label);
    c.mean[metric] = x;
    st.conditions.push_back(c);
  }
  return st;
}
}  // namespace

TEST(Scoreboard, testThatEachPaperNumberHasItsRatioAndCountsWithin25Percent) {
  Scenario s;
  s.name = "t";
  for (const auto& [label, paper] : std::vector<std::pair<std::string, double>>{{"0", 1.0}, {"0.3", 2.0}, {"1", 4.0}}) {
    PaperRow r;
    r.condition = label;
    r.metrics["time_s"] = paper;
    s.paper.push_back(r);
  }
  // 1.25 is within, 0.7 is not, 4.0 is exact.
  const StudyResult st = study_with("time_s", {{"0", 1.25}, {"0.3", 1.4}, {"1", 4.0}});
  const Scoreboard b = score({{&s, &st}});
  LONGS_EQUAL(3, b.numbers.size());
  DOUBLES_EQUAL(1.25, b.numbers[0].ratio, 1e-12);
  DOUBLES_EQUAL(0.7, b.numbers[1].ratio, 1e-12);
  LONGS_EQUAL(2, b.within());
  // The objective is the sum of the squared log ratios.
  DOUBLES_EQUAL(std::pow(std::log(1.25), 2) + std::pow(std::log(0.7), 2), b.objective(), 1e-12);
}

TEST(Scoreboard, testThatAnOrderingHoldsOnlyInThePapersOrderAndPenalisesTheWrongPair) {
  Scenario s;
  s.name = "t";
  PaperOrdering order;
  order.metric = "time_s";
  order.order = {"0", "0.3", "1"};
  PaperOrdering lowest;
  lowest.metric = "time_s";
  lowest.lowest = "0.3";
  s.paper_orderings = {order, lowest};
  for (const char* label : {"0", "0.3", "1"}) {
    PaperRow r;
    r.condition = label;
    r.metrics["time_s"] = 1;
    s.paper.push_back(r);
  }
  const StudyResult right = study_with("time_s", {{"0", 1.0}, {"0.3", 2.0}, {"1", 3.0}});
  const Scoreboard good = score({{&s, &right}});
  CHECK(good.orderings[0].held);
  CHECK(!good.orderings[1].held);  // 0.3 is not the lowest: 0 is
  DOUBLES_EQUAL(0.0, good.orderings[0].penalty, 0.0);
  DOUBLES_EQUAL(std::pow(std::log(2.0) + 0.02, 2), good.orderings[1].penalty, 1e-12);
  const StudyResult swapped = study_with("time_s", {{"0", 2.0}, {"0.3", 1.0}, {"1", 3.0}});
  const Scoreboard bad = score({{&s, &swapped}});
  CHECK(!bad.orderings[0].held);
  CHECK(bad.orderings[1].held);
  DOUBLES_EQUAL(std::pow(std::log(2.0) + 0.02, 2), bad.orderings[0].penalty, 1e-12);
  LONGS_EQUAL(1, bad.held());
}

TEST(Scoreboard, testThatABelowOrderingComparesTwoScenarios) {
  Scenario slow, fast;
  slow.name = "slow";
  fast.name = "fast";
  PaperOrdering o;
  o.metric = "mean_error_px";
  o.below = "fast";
  slow.paper_orderings = {o};
  const StudyResult a = study_with("mean_error_px", {{"", 0.3}});
  const StudyResult b = study_with("mean_error_px", {{"", 0.5}});
  CHECK(score({{&slow, &a}, {&fast, &b}}).orderings[0].held);
  CHECK(!score({{&slow, &b}, {&fast, &a}}).orderings[0].held);
}

TEST(Scoreboard, testThatCalibratedValuesReplaceOrJoinTheirTableAndNothingElse) {
  const std::string text = "[operator]\nkind = \"human\"\ndrift_rms_N = 0.12  # old\n\n[study]\ndrift_rms_N = 7\n";
  const std::string out = with_table_keys(text, "operator", {{"drift_rms_N", 0.25}, {"anticipation", 0.4}});
  CHECK_TEXT(contains(out, "[operator]\nkind = \"human\"\ndrift_rms_N = 0.25   # vfsim calibrate") &&
                 contains(out, "anticipation = 0.4   # vfsim calibrate") && contains(out, "\n\n[study]\ndrift_rms_N = 7\n"),
             out.c_str());
  CHECK(out.find("# old") == std::string::npos);
  // A table the text lacks is added at its end.
  const std::string robot = with_table_keys(text, "robot", {{"compliance_m_per_N", 3e-5}});
  CHECK_TEXT(contains(robot, "drift_rms_N = 7\n\n[robot]\ncompliance_m_per_N = 3e-05   # vfsim calibrate"), robot.c_str());
}

TEST(Scoreboard, testThatAFailedWriteLeavesEveryScenarioAsItWas) {
  // The three user studies in a folder of their own, the last one's staging
  // file blocked by a directory of its name: calibrate --write must then
  // change none of the three.
  const std::string dir = std::string(VF_TEST_TMP_DIR) + "/calibrate_write";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<std::string> names = {"table1_user_study.toml", "table3_avoidance.toml", "table5_micro_expert.toml"};
  std::vector<std::string> before;
  // Without their "# vfsim calibrate" marks, so that a rewrite shows even
  // where a value is the same.
  const std::string mark = "   # vfsim calibrate";
  for (const std::string& n : names) {
    std::string text = read_file(std::string(VF_SOURCE_DIR) + "/host_sim/scenarios/" + n);
    for (std::size_t at = text.find(mark); at != std::string::npos; at = text.find(mark, at))
      text.erase(at, text.find('\n', at) - at);
    std::ofstream(dir + "/" + n) << text;
    before.push_back(text);
  }
  fs::create_directories(dir + "/" + names.back() + ".tmp");
  CalibrateOptions o;
  o.scenario_dir = dir;
  o.subjects = 1;
  o.trials = 1;
  o.rounds = 0;
  o.write = true;
  std::ostringstream out, err;
  LONGS_EQUAL(2, calibrate_command(o, out, err));
  CHECK_TEXT(contains(err.str(), names.back() + ".tmp (no scenario was rewritten)"), err.str().c_str());
  for (std::size_t i = 0; i < names.size(); ++i) STRCMP_EQUAL(before[i].c_str(), read_file(dir + "/" + names[i]).c_str());
  for (std::size_t i = 0; i + 1 < names.size(); ++i) CHECK(!fs::exists(dir + "/" + names[i] + ".tmp"));
  // Unblocked, the same command rewrites all three.
  fs::remove(dir + "/" + names.back() + ".tmp");
  std::ostringstream out2, err2;
  LONGS_EQUAL_TEXT(0, calibrate_command(o, out2, err2), err2.str().c_str());
  for (const std::string& n : names) {
    CHECK_TEXT(contains(out2.str(), " keys into " + dir + "/" + n + "\n"), out2.str().c_str());
    CHECK_TEXT(contains(read_file(dir + "/" + n), mark), n.c_str());
    CHECK(!fs::exists(dir + "/" + n + ".tmp"));
  }
}

TEST(Scoreboard, testThatEveryFittedKeySetsAScenarioField) {
  Scenario s;
  set_fit_key(s, "drift_rms_N", 0.3);
  set_fit_key(s, "robot.compliance_m_per_N", 4e-5);
  DOUBLES_EQUAL(0.3, s.op.human.drift_rms_N, 0.0);
  DOUBLES_EQUAL(4e-5, s.robot.compliance_m_per_N, 0.0);
  bool refused = false;
  try {
    set_fit_key(s, "max_speed", 1);
  } catch (const vfsim::ConfigError&) {
    refused = true;
  }
  CHECK(refused);
}
