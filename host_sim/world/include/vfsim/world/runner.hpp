#pragma once
// The lock-step runner: each tick the world (operator, force sensor, camera,
// robot) and the controller advance together, deterministically for a seed.
#include "vfsim/world/controller.hpp"
#include "vfsim/world/scenario.hpp"

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vfsim::world {

// One tick of the trace (trace.csv columns, in this order).
struct TraceRow {
  double t_s;
  double tip_x_m, tip_y_m;         // tool tip (what the camera sees)
  double enc_x_m, enc_y_m;         // encoder position (what the controller sees)
  double f_hand_x_N, f_hand_y_N;   // the operator's push
  double f_meas_x_N, f_meas_y_N;   // the controller's measured force
  double v_cmd_x_m_s, v_cmd_y_m_s; // fixture output
  double v_x_m_s, v_y_m_s;         // true axis velocity
  double duty_x, duty_y;
  double vision_error_px;          // latest tracker measurement, |e| in pixels
  double true_error_m;             // tip to printed path (or to target)
  double path_x_m, path_y_m;       // nearest printed-path point
  double half_width_px;            // tracker's tube half-width (0 if none)
  double c_tau_eff;
  int mode;                        // vf::Mode
  std::uint32_t faults;
  int phase;                       // 0 tare, 1 task
};

// A metric with no samples (no task tick, no measurement of the path in the
// whole task, no obstacle in the task) is NaN: null in summary.json and
// results.json, "n/a" where printed.
struct RunMetrics {
  static constexpr double kNoData = std::numeric_limits<double>::quiet_NaN();
  double time_s = 0;               // task time (after the tare)
  bool completed = false;          // reached the end of the path / the target
  bool reached_target = false;
  double mean_error_px = kNoData;  // vision error, as the paper measures it (0 px before the first measurement)
  double max_error_px = kNoData;
  double mean_error_m = kNoData;   // the same in metres
  double mean_error_px_no_reversals = kNoData;  // excluding +-0.25 s around motor reversals
  double true_mean_error_m = kNoData;  // ground truth: tip to printed path
  double true_max_error_m = kNoData;
  double true_mean_error_px = kNoData;
  std::int64_t exits = 0;          // ticks > 1 um outside a hard tube (printed width) or hard cone
  std::int64_t faults = 0;         // fault onsets
  std::uint32_t fault_bits = 0;
  double avoidance_time_s = kNoData;  // Table III (an "avoid" task only)
  double path_time_s = kNoData;
  double obstacle_intrusion_m = kNoData;
  double time_after_switch_s = kNoData;  // Table VI: from entering S(rho) to the target
  double late_mean_error_px = kNoData;   // over the second half of the task (Fig. 8's "soon after")
  std::int64_t ticks = 0;
  std::uint32_t frames = 0;
  std::uint32_t frames_dropped = 0;
  std::string failure;             // empty on success, else why the run stopped
  std::string trace_sha256;        // of the trace rows (when traced)
  std::string telemetry_sha256;    // of the firmware's host-link byte stream (runtime loop)
  double metric(const std::string& name) const;  // by the names of known_metrics()
};

struct RunOptions {
  bool record_trace = true;
  bool hash_trace = true;
  // --tracker process: this vftrack executable plays the tracker, over a pty
  // (tracker_process.hpp); empty: the in-process tracker.
  std::string tracker_vftrack;
  // Another controller than the scenario's (vfsim hil: the firmware over
  // serial links). Gets the calibrated configuration; empty: the scenario's.
  std::function<std::unique_ptr<ControllerUnderTest>(const ControllerSpec&, const Scenario&)> make_controller;
  // A run that stops on an error (a HIL target gone) ends with the failure
  // recorded and its trace kept, instead of throwing.
  bool keep_partial_on_error = false;
  // run_study with record_trace: the study's trace.csv, written as the runs
  // go (each run streams its rows to a part file beside it; the parts are
  // joined in run order at the end), instead of RunResult::trace in memory.
  // A study whose projected trace is over kMaxTraceBytes is refused.
  std::string trace_csv;
  // run_once with record_trace: the stream its rows go to (nullptr:
  // RunResult::trace), with this in the condition column.
  std::ostream* trace_out = nullptr;
  std::string trace_condition;
};

// trace.csv: about 270 bytes a row in the shipped scenarios, 310 at most.
constexpr std::uint64_t kTraceRowBytes = 320;
constexpr std::uint64_t kMaxTraceBytes = 4'000'000'000;
// The most bytes a scenario's trace.csv can take: every traced run going on
// to its time limit (tare_s + duration_s, at tick_hz).
std::uint64_t projected_trace_bytes(const Scenario& s);
// "" when the projected trace is within kMaxTraceBytes, else why not, with
// the keys to change.
std::string trace_size_problem(const Scenario& s);

struct RunResult {
  RunMetrics metrics;
  std::vector<TraceRow> trace;
  int subject = 0;
  int trial = 0;
  double sweep_value = 0;
};

// One run of a scenario (no study expansion) for a subject and trial.
RunResult run_once(const Scenario& s, int subject, int trial, const RunOptions& opt);

// A study: every sweep value x subjects x trials.
struct ConditionResult {
  std::string label;               // the sweep value ("" when no sweep)
  double value = 0;
  std::vector<RunResult> runs;
  std::map<std::string, double> mean;          // over all runs
  std::map<std::string, double> subject_sd;    // sd of the subjects' means
  std::map<std::string, std::vector<double>> subject_means;
};

// One test of Tables II / IV (stats.hpp, study_ttests): is b lower than a?
struct TTestRow {
  std::string a, b, metric;
  double t = 0, dof = 0, p_one_sided = 1;
  bool completed_only = false;        // over completed runs (a time metric)
  bool direction_from_paper = false;  // b is lower in the paper's rows
};

struct StudyResult {
  std::vector<ConditionResult> conditions;
  std::vector<TTestRow> ttests;
  double simulated_s = 0;
  double wall_s = 0;
};

// Runs the study on `threads` threads (1: in this thread). Runs are
// independent and seeded by (seed, condition, subject, trial), so the result
// does not depend on the thread count. `progress` (may be empty) gets
// (done, total) after each run.
StudyResult run_study(const Scenario& s, const RunOptions& opt, int threads,
                      const std::function<void(int, int)>& progress = {});

std::string condition_label(double value);

}  // namespace vfsim::world
