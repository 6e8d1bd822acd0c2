#pragma once
// What a run leaves in its output directory: trace.csv, summary.json and the
// plots (rendered by host_sim/plots/plot_run.py with /usr/bin/python3).
#include "vfsim/world/runner.hpp"

#include <ostream>
#include <string>

namespace vfsim::world {

// trace.csv: the header line, and one row (the runner writes them as a run
// goes; RunOptions::trace_csv). The stream needs std::setprecision(kTraceDigits).
constexpr int kTraceDigits = 9;
void write_trace_header(std::ostream& out);
void write_trace_row(std::ostream& out, const std::string& condition, int subject, int trial, const TraceRow& t);
void write_summary_json(std::ostream& out, const Scenario& s, const StudyResult& study);
// A metric as printed: with `fixed_digits` after the point (-1: six
// significant digits), or "n/a" for one with no data (NaN).
std::string format_metric(double x, int fixed_digits = -1);
// A JSON string literal of `s`.
std::string json_string(const std::string& s);
// Renders the PNG plots of DIR; returns false (with the reason in `why`) if
// the plot script could not run.
bool render_plots(const std::string& dir, std::string* why);

}  // namespace vfsim::world
