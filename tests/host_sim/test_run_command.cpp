// `vfsim run` and `vfsim paper` as a user meets them: a trace too large is
// refused before anything is written, the trace streams to disk in run
// order, a metric with no data is null and "n/a", names that would share a
// directory are refused, and Ctrl-C leaves the partial trace and summary.
#include "toml_reader.hpp"
#include "vfsim/world/commands.hpp"
#include "vfsim/world/hil.hpp"
#include "vfsim/world/outputs.hpp"
#include "vfsim/world/runner.hpp"

#include <nlohmann/json.hpp>

#include "support/text_files.hpp"
#include "support/threaded_test_group.hpp"

#include <CppUTest/TestHarness.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <thread>

using namespace vfsim::world;
namespace fs = std::filesystem;

namespace {

// A line the camera never sees: 1 m away from the tool, which the
// autonomous operator therefore never pushes; the run goes on to its limit.
std::string unseen_path_scenario(const std::string& name, const std::string& scenario_keys,
                                 const std::string& output = "") {
  return "[scenario]\nname = \"" + name + "\"\n" + scenario_keys +
         "\n[path]\nkind = \"line\"\nstart_m = [1.0, 0.0]\nend_m = [1.1, 0.0]\n"
         "[task]\nkind = \"follow\"\nstart_m = [0.0, 0.0]\n"
         "[controller]\nfixture = \"curve\"\n[operator]\nkind = \"autonomous\"\n" + output;
}

std::string tmp(const std::string& name) { return std::string(VF_TEST_TMP_DIR) + "/run_command_" + name; }

std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

using vf::test::contains;
using vf::test::contains_in_order;
using vf::test::read_file;

bool has_part_files(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (contains(e.path().filename().string(), ".part")) return true;
  return false;
}

Scenario shipped(const std::string& name) {
  return load_scenario(std::string(VF_SOURCE_DIR) + "/host_sim/scenarios/" + name + ".toml");
}

}  // namespace

TEST_GROUP(RunCommand) {
  void setup() override { vf_test::ThreadedAllocations::setup(); }
  void teardown() override { vf_test::ThreadedAllocations::teardown(); }
};

TEST(RunCommand, testThatATraceProjectedOverTheLimitIsRefusedBeforeAnythingIsWritten) {
  // An hour at 10 kHz, every run traced: 36 million rows, over 4 GB.
  const std::string file = write_file(
      tmp("huge.toml"), unseen_path_scenario("huge", "tick_hz = 10000\nduration_s = 3600", "[output]\ntrace = \"all\"\n"));
  const std::string out_dir = tmp("huge_out");
  fs::remove_all(out_dir);
  std::ostringstream out, err;
  RunCommandOptions o;
  o.plots = false;
  LONGS_EQUAL(2, run_command(file, out_dir, o, out, err));
  CHECK_TEXT(contains(err.str(), "[scenario] duration_s = 3600"), err.str().c_str());
  CHECK_TEXT(contains(err.str(), "[output] trace"), err.str().c_str());
  CHECK_TEXT(contains(err.str(), "GB"), err.str().c_str());
  CHECK_FALSE(fs::exists(out_dir));
  // The same hour untraced is fine; so is every shipped scenario.
  CHECK(trace_size_problem(load_scenario(write_file(
            tmp("huge_untraced.toml"), unseen_path_scenario("huge", "tick_hz = 10000\nduration_s = 3600",
                                                            "[output]\ntrace = \"none\"\n"))))
            .empty());
  for (const auto& e : fs::directory_iterator(std::string(VF_SOURCE_DIR) + "/host_sim/scenarios"))
    if (e.path().extension() == ".toml") STRCMP_EQUAL("", trace_size_problem(load_scenario(e.path().string())).c_str());
}

TEST(RunCommand, testThatTheStreamedTraceIsEveryRunsRowsInRunOrder) {
  Scenario s = shipped("table1_user_study");
  s.study.subjects = 2;
  s.study.trials = 2;
  s.study.sweep_values = {0.0, 1.0};
  s.duration_s = 0.5;
  s.output.trace = OutputSpec::Trace::All;
  // In memory, one thread: the rows as they always were.
  const StudyResult in_memory = run_study(s, RunOptions{}, 1);
  std::ostringstream expected;
  expected << std::setprecision(kTraceDigits);
  write_trace_header(expected);
  std::size_t rows = 0;
  for (const ConditionResult& c : in_memory.conditions)
    for (const RunResult& r : c.runs)
      for (const TraceRow& t : r.trace) {
        write_trace_row(expected, c.label, r.subject, r.trial, t);
        ++rows;
      }
  CHECK(rows > 8 * 500);
  // Streamed, on three threads (runs finish out of order).
  const std::string dir = tmp("streamed");
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunOptions streamed;
  streamed.trace_csv = dir + "/trace.csv";
  const StudyResult on_disk = run_study(s, streamed, 3);
  const std::string got = read_file(streamed.trace_csv);
  CHECK(got == expected.str());
  CHECK_FALSE(has_part_files(dir));
  for (const ConditionResult& c : on_disk.conditions)
    for (const RunResult& r : c.runs) CHECK(r.trace.empty());  // nothing held in memory
}

TEST(RunCommand, testThatACameraThatNeverSawThePathReportsNoDataNotZero) {
  const std::string file = write_file(tmp("unseen.toml"), unseen_path_scenario("unseen", "duration_s = 0.5"));
  const std::string out_dir = tmp("unseen_out");
  fs::remove_all(out_dir);
  std::ostringstream out, err;
  RunCommandOptions o;
  o.plots = false;
  LONGS_EQUAL(1, run_command(file, out_dir, o, out, err));  // the time limit: the task was not done
  CHECK_TEXT(contains(out.str(), "mean error n/a px"), out.str().c_str());
  const nlohmann::json summary = nlohmann::json::parse(read_file(out_dir + "/summary.json"));
  for (const char* key : {"mean_error_px", "max_error_px", "mean_error_m", "mean_error_px_no_reversals",
                          "late_mean_error_px", "avoidance_time_s", "obstacle_intrusion_m"})
    CHECK_TEXT(summary.at(key).is_null(), key);
  // What was measured still is: the tool's distance to the printed path.
  CHECK(summary.at("true_mean_error_m").is_number());
  CHECK(summary.at("conditions").at(0).at("mean").at("avoidance_time_s").is_null());
}

TEST(RunCommand, testThatARerunLeavesNoPlotOfTheEarlierRun) {
  const std::string file = write_file(tmp("rerun.toml"), unseen_path_scenario("rerun", "duration_s = 0.1"));
  const std::string out_dir = tmp("rerun_out");
  fs::remove_all(out_dir);
  fs::create_directories(out_dir);
  write_file(out_dir + "/error.png", "an earlier run's plot");
  write_file(out_dir + "/notes.txt", "the user's own file");
  std::ostringstream out, err;
  RunCommandOptions o;
  o.plots = false;
  run_command(file, out_dir, o, out, err);
  CHECK_FALSE(fs::exists(out_dir + "/error.png"));
  CHECK(fs::exists(out_dir + "/notes.txt"));
  CHECK(fs::exists(out_dir + "/summary.json"));
}

TEST(RunCommand, testThatWithoutATerminalProgressComesAsLinesWithTheWallTimeAndASummary) {
  const std::string dir = tmp("progress_scenarios");
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_file(dir + "/a.toml", unseen_path_scenario("a", "duration_s = 0.1", "[output]\nplots = false\n"));
  write_file(dir + "/b.toml", unseen_path_scenario("b", "duration_s = 0.1", "[output]\nplots = false\n"));
  const std::string out_dir = tmp("progress_out");
  const std::string err_path = tmp("progress.stderr");
  fs::remove_all(out_dir);
  // stderr to a file: not a terminal.
  const std::string cmd = std::string(VFSIM_EXE) + " paper --out " + out_dir + " --scenarios " + dir + " > /dev/null 2> " + err_path;
  CHECK_EQUAL(0, std::system(cmd.c_str()) == 0 ? 0 : 1);
  const std::string e = read_file(err_path);
  CHECK_TEXT(contains_in_order(e, {"vfsim paper: scenarios [1/2] ", " s (1 run, 0 completed)\n"}), e.c_str());
  CHECK_TEXT(contains(e, "vfsim paper: scenarios [2/2] "), e.c_str());
  CHECK_TEXT(contains_in_order(e, {"vfsim paper: scenarios [2/2] ", "vfsim paper: report written in ", " s (scenarios ",
                                    " s, plots ", " s)\n"}),
             e.c_str());
  CHECK(e.find('\r') == std::string::npos);
}

TEST(RunCommand, testThatTwoScenariosOfOneNameInAPaperRunAreRefused) {
  const std::string dir = tmp("same_names");
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_file(dir + "/a.toml", unseen_path_scenario("same", "duration_s = 0.1"));
  write_file(dir + "/b.toml", unseen_path_scenario("same", "duration_s = 0.1"));
  const std::string out_dir = tmp("same_names_out");
  fs::remove_all(out_dir);
  PaperCommandOptions o;
  o.scenario_dir = dir;
  o.plots = false;
  std::ostringstream out, err;
  LONGS_EQUAL(2, paper_command(out_dir, o, out, err));
  CHECK_TEXT(contains(err.str(), "b.toml: [scenario] name = \"same\" is also the name of"), err.str().c_str());
  CHECK_TEXT(contains(err.str(), "a.toml"), err.str().c_str());
  CHECK_FALSE(fs::exists(out_dir));
}

TEST(RunCommand, testThatCtrlCWritesThePartialTraceAndSummaryAndExitsOne) {
  // An hour of simulated time, far more than the few seconds it is given.
  const std::string file =
      write_file(tmp("long.toml"), unseen_path_scenario("long", "duration_s = 3600", "[output]\ntrace = \"all\"\n"));
  const std::string out_dir = tmp("long_out");
  fs::remove_all(out_dir);
  const std::string err_path = tmp("long.stderr");
  const pid_t pid = fork();
  if (pid == 0) {
    const int null_fd = ::open("/dev/null", O_WRONLY);
    const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (null_fd < 0 || err_fd < 0 || dup2(null_fd, 1) < 0 || dup2(err_fd, 2) < 0) _exit(127);
    execl(VFSIM_EXE, VFSIM_EXE, "run", file.c_str(), "--out", out_dir.c_str(), "--no-plots", "--threads", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  CHECK(pid > 0);
  // Started: its trace is on its way (bounded wait).
  const auto t0 = std::chrono::steady_clock::now();
  auto waited_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  while (!fs::exists(out_dir + "/trace.csv.part0") && waited_s() < 30)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK_TEXT(fs::exists(out_dir + "/trace.csv.part0"), "vfsim run did not start its trace within 30 s");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  CHECK_EQUAL(0, kill(pid, SIGINT));
  int status = 0;
  pid_t done = 0;
  while ((done = waitpid(pid, &status, WNOHANG)) == 0 && waited_s() < 60)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL("vfsim run did not end within 60 s of SIGINT");
  }
  CHECK_TEXT(WIFEXITED(status), "vfsim run was killed by the signal instead of ending");
  LONGS_EQUAL(1, WEXITSTATUS(status));
  const std::string summary = read_file(out_dir + "/summary.json");
  CHECK_TEXT(contains(summary, "\"failure\": \"interrupted at t = "), summary.c_str());
  CHECK(contains(summary, "\"completed\": false"));
  CHECK(contains(read_file(err_path), "interrupted"));
  // The trace: the header and the rows up to the interrupt, short of the hour.
  std::ifstream trace(out_dir + "/trace.csv");
  std::string line, last;
  std::size_t lines = 0;
  while (std::getline(trace, line)) {
    last = line;
    ++lines;
  }
  CHECK(lines > 100);
  CHECK(lines < 3600 * 1000);
  CHECK(contains(last, ",1") || contains(last, ",0"));  // a whole last row (its phase column)
  CHECK_FALSE(has_part_files(out_dir));
}

TEST(RunCommand, testThatARunThatCannotStartLeavesNoTraceAndNoFolderOfItsOwn) {
  // A firmware that exits at once: no session starts, so no run happens.
  // Only the firmware's log (the folder holds it) may stay, never a trace or
  // a summary that would look like a result.
  const std::string out_dir = tmp("cannot_start");
  fs::remove_all(out_dir);
  HilOptions hil;
  hil.target = "host-process";
  hil.firmware = "/bin/false";
  RunCommandOptions o;
  o.plots = false;
  o.hil = &hil;
  std::ostringstream out, err;
  LONGS_EQUAL(2, run_command(std::string(VF_SOURCE_DIR) + "/tests/hil/baseline.toml", out_dir, o, out, err));
  CHECK_TRUE_TEXT(contains(err.str(), "/bin/false"), err.str().c_str());
  CHECK_FALSE(fs::exists(out_dir + "/trace.csv"));
  CHECK_FALSE(fs::exists(out_dir + "/summary.json"));
  if (fs::exists(out_dir)) CHECK_FALSE(has_part_files(out_dir));
  // With nothing of the firmware's either, the folder goes too.
  HilOptions no_log = hil;
  no_log.log_path = "/dev/null";
  o.hil = &no_log;
  fs::remove_all(out_dir);
  LONGS_EQUAL(2, run_command(std::string(VF_SOURCE_DIR) + "/tests/hil/baseline.toml", out_dir, o, out, err));
  CHECK_FALSE_TEXT(fs::exists(out_dir), "an empty output folder was left behind");
}
