#pragma once
// What a run leaves in its output directory: trace.csv, summary.json and the
// plots (rendered by host_sim/plots/plot_run.py with /usr/bin/python3).
#include "vfsim/world/runner.hpp"

#include <ostream>
#include <string>

namespace vfsim::world {

void write_trace_csv(const std::string& file, const StudyResult& study);
void write_summary_json(std::ostream& out, const Scenario& s, const StudyResult& study);
// A JSON string literal of `s`.
std::string json_string(const std::string& s);
// Renders the PNG plots of DIR; returns false (with the reason in `why`) if
// the plot script could not run.
bool render_plots(const std::string& dir, std::string* why);

}  // namespace vfsim::world
