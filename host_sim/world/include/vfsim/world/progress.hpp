#pragma once
// Progress of a long job (vfsim paper, compare, run, hil, stress): on a
// terminal a live bar; otherwise one line per finished item with its wall
// time, so a log or CI shows the job advancing; and a closing summary with
// the time of each phase (runs, plots) and the total.
//
//   Progress p(std::cerr, "vfsim paper", isatty(STDERR_FILENO) != 0);
//   p.phase("scenarios", 12);
//   p.done("table1_user_study", 12.3);   // any thread
//   p.phase("plots", 12); ...
//   p.finish();                          // "vfsim paper: done in 48.2 s (scenarios 40.1 s, plots 8.1 s)"
#include <chrono>
#include <mutex>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace vfsim::world {

class Progress {
 public:
  // `live`: redraw one bar line (a terminal); else print lines. A disabled
  // reporter prints nothing.
  Progress(std::ostream& out, std::string command, bool live, bool enabled = true);
  // Starts a phase of `total` items (ends the previous one).
  void phase(const std::string& name, int total);
  // One item of the phase finished after `wall_s` (thread-safe). With
  // `min_line_interval_s` > 0, lines (not the bar) come at most that often,
  // and always for the last item.
  void done(const std::string& item, double wall_s, const std::string& note = "");
  void set_min_line_interval(double seconds) { min_line_interval_s_ = seconds; }
  // Ends the last phase and prints the closing summary.
  void finish(const std::string& what = "done");
  // Seconds since construction.
  double elapsed_s() const;

 private:
  void end_phase();
  std::ostream& out_;
  std::string command_;
  bool live_, enabled_;
  double min_line_interval_s_ = 0;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, phase_start_;
  double last_line_s_ = -1e9;
  std::string phase_;
  int total_ = 0, finished_ = 0;
  std::vector<std::pair<std::string, double>> phase_times_;
};

}  // namespace vfsim::world
