#pragma once
// The `vfsim run` and `vfsim paper` subcommands, as library functions that
// host_sim/src/vfsim_main.cpp wires to CLI11.
#include <ostream>
#include <string>

namespace vfsim::world {

struct HilOptions;

struct RunCommandOptions {
  int threads = 0;        // 0: one per core
  bool plots = true;
  bool progress = true;   // a bar on a terminal, else lines (progress.hpp)
  std::string vftrack;    // --tracker process: the vftrack executable; empty: the in-process tracker
  // vfsim hil: every run drives the firmware over serial links (hil.hpp),
  // one run at a time; the command's name in messages is then "vfsim hil".
  const HilOptions* hil = nullptr;
};

// vfsim run SCENARIO.toml --out DIR: writes DIR/trace.csv, DIR/summary.json and
// the plots. Returns 0 when every run completed its task, 1 when a run failed
// (its trace up to that point is still written, and the failure is printed),
// 2 on a bad scenario file or an unwritable DIR.
int run_command(const std::string& scenario_path, const std::string& out_dir, const RunCommandOptions& opt,
                std::ostream& out, std::ostream& err);

struct PaperCommandOptions {
  std::string scenario_dir;  // empty: the shipped host_sim/scenarios
  int threads = 0;
  bool plots = true;
  bool progress = true;
};

// vfsim paper --out DIR: every scenario, the side-by-side tables on `out`,
// DIR/report.md and DIR/results.json, one sub-directory per scenario.
int paper_command(const std::string& out_dir, const PaperCommandOptions& opt, std::ostream& out,
                  std::ostream& err);

}  // namespace vfsim::world

namespace vfsim::world {

struct CompareCommandOptions {
  std::string scenario_dir;  // empty: the shipped host_sim/scenarios
  int threads = 0;
  bool progress = true;      // a bar on a terminal, else a line per study (progress.hpp)
};

// vfsim compare --out DIR: the paper's vision scheme and the
// runtime's latency compensation + curvature feed-forward, side by side on
// the macro baselines (1 and 10 mm/s), the micro baseline and the Table I
// study. Prints, per scenario and condition, both schemes' mean and max
// error and execution time and the ratios new/paper; writes DIR/compare.md,
// DIR/compare.json (full precision, null for no data) and DIR/compare.csv.
// Returns 0, or 2 on a bad scenario or an unwritable DIR.
int compare_command(const std::string& out_dir, const CompareCommandOptions& opt, std::ostream& out,
                    std::ostream& err);

}  // namespace vfsim::world
