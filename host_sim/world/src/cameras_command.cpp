#include "vfsim/world/cameras_command.hpp"

#include "vfsim/world/outputs.hpp"
#include "vfsim/world/runner.hpp"
#include "vfsim/world/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace vfsim::world {

namespace {

// The robot-only baselines of III-B (the paper: 0.28, 0.53, < 0.4 and 0.96 px).
const char* const kBaselines[] = {"baseline_macro_1mms.toml", "baseline_macro_10mms.toml", "offpath_line.toml",
                                  "baseline_micro_0p1mms.toml"};
const char* const kMetrics[] = {"mean_error_px", "late_mean_error_px", "max_error_px", "true_mean_error_px",
                                "time_s"};

double metric(const ConditionResult& c, const std::string& name) {
  const auto it = c.mean.find(name);
  return it == c.mean.end() ? std::nan("") : it->second;
}

// The paper's number for the scenario's mean error, from its [[paper.row]]
// (offpath_line's is the prose of Fig. 8).
std::string paper_value(const Scenario& s) {
  for (const PaperRow& row : s.paper)
    if (const auto it = row.metrics.find("mean_error_px"); it != row.metrics.end())
      return format_metric(it->second, 2);
  return s.name == "offpath_line" ? "< 0.4 (after the approach)" : "-";
}

}  // namespace

int cameras_command(const std::string& out_dir, const CamerasCommandOptions& opt, std::ostream& out,
                    std::ostream& err) {
  const std::string dir = opt.scenario_dir.empty() ? std::string(VFSIM_SCENARIO_DIR) : opt.scenario_dir;
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  std::ofstream md(out_dir + "/cameras.md");
  if (ec || !md) {
    err << "vfsim cameras: cannot write " << out_dir << "/cameras.md\n";
    return 2;
  }
  std::vector<Scenario> scenarios;
  for (const char* file : kBaselines) {
    try {
      scenarios.push_back(load_scenario(dir + "/" + file));
    } catch (const std::exception& e) {
      err << "vfsim cameras: " << e.what() << "\n";
      return 2;
    }
  }
  const int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  std::ostringstream table;
  table << "| scenario | paper mean px | camera | mean error px | late mean error px | max error px | "
           "true mean error px | time s | wall s |\n"
        << "|---|---|---|---|---|---|---|---|---|\n";
  RunOptions ro;
  ro.record_trace = false;
  ro.hash_trace = false;
  bool all_completed = true;
  for (const Scenario& base : scenarios) {
    for (const CameraKind kind : {CameraKind::Model, CameraKind::Image}) {
      Scenario s = base;
      s.image_camera.kind = kind;
      const StudyResult r = run_study(s, ro, threads);
      for (const ConditionResult& c : r.conditions) {
        table << "| " << s.name << " | " << paper_value(s) << " | " << (kind == CameraKind::Image ? "image" : "model");
        for (const char* m : kMetrics) table << " | " << format_metric(metric(c, m), 3);
        table << " | " << format_metric(r.wall_s, 1) << " |\n";
        for (const RunResult& run : c.runs) all_completed = all_completed && run.metrics.completed;
      }
    }
  }
  out << table.str();
  md << "# vfsim cameras: the robot-only baselines with the camera model and with rendered images\n\n"
     << "`model`: the geometric camera model (noise parameters of docs/world-models.md); `image`: frames "
        "rendered from the same camera pose and searched by the image tracker (docs/vftrack.md), with no "
        "noise parameter of the model. Errors in px of each scenario's camera.\n\n"
     << table.str();
  if (!all_completed) out << "(a run did not complete its task)\n";
  return all_completed ? 0 : 1;
}

}  // namespace vfsim::world
