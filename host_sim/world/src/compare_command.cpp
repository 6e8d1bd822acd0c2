#include "vfsim/world/commands.hpp"

#include "vfsim/world/outputs.hpp"
#include "vfsim/world/progress.hpp"
#include "vfsim/world/runner.hpp"
#include "vfsim/world/stats.hpp"
#include "vfsim/world/scenario.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace vfsim::world {

namespace {

const char* const kScenarios[] = {"baseline_macro_1mms.toml", "baseline_macro_10mms.toml",
                                  "baseline_micro_0p1mms.toml", "table1_user_study.toml"};

// What is compared: the paper's vision error (mean, max), the ground-truth
// error of the tip to the printed path (mean, max), and the task time.
const char* const kMetrics[] = {"mean_error_px", "max_error_px", "true_mean_error_px", "true_max_error_m", "time_s"};

std::string fmt(double x, int precision) { return format_metric(x, precision); }

double metric_mean(const ConditionResult& c, const std::string& name) {
  if (name == "true_max_error_m") {
    // Not among the study means: average the runs here.
    std::vector<double> runs;
    for (const RunResult& r : c.runs)
      if (std::isfinite(r.metrics.true_max_error_m)) runs.push_back(r.metrics.true_max_error_m);
    return mean(runs);
  }
  const auto it = c.mean.find(name);
  return it == c.mean.end() ? std::nan("") : it->second;
}

}  // namespace

int compare_command(const std::string& out_dir, const CompareCommandOptions& opt, std::ostream& out,
                    std::ostream& err) {
  const std::string dir = opt.scenario_dir.empty() ? std::string(VFSIM_SCENARIO_DIR) : opt.scenario_dir;
  std::vector<Scenario> scenarios;
  for (const char* file : kScenarios) {
    try {
      scenarios.push_back(load_scenario(dir + "/" + file));
    } catch (const std::exception& e) {
      err << "vfsim compare: " << e.what() << "\n";
      return 2;
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  std::ofstream md(out_dir + "/compare.md");
  if (ec || !md) {
    err << "vfsim compare: cannot write " << out_dir << "/compare.md\n";
    return 2;
  }
  const int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  Progress progress(err, "vfsim compare", isatty(STDERR_FILENO) != 0, opt.progress);
  progress.phase("studies", static_cast<int>(2 * scenarios.size()));
  std::ostringstream table;
  // The units are in the column names; the micrometres of the max error are the ones column "true max error um" had.
  table << "| scenario | condition | scheme | mean_error_px | max_error_px | true_mean_error_px | true_max_error_um | time_s |\n"
        << "|---|---|---|---|---|---|---|---|\n";
  std::ostringstream csv;
  csv << std::setprecision(17) << "scenario,condition,scheme";
  for (const char* m : kMetrics) csv << "," << m;
  csv << "\n";
  nlohmann::json js;
  js["metrics"] = kMetrics;
  js["rows"] = nlohmann::json::array();
  RunOptions ro;
  ro.record_trace = false;
  ro.hash_trace = false;
  for (const Scenario& loaded : scenarios) {
    Scenario paper_s = loaded;
    Scenario new_s = loaded;
    paper_s.controller.vision_compensated = false;
    new_s.controller.vision_compensated = true;
    const StudyResult a = run_study(paper_s, ro, threads);
    progress.done(paper_s.name + " paper", a.wall_s);
    const StudyResult b = run_study(new_s, ro, threads);
    progress.done(new_s.name + " compensated", b.wall_s);
    for (std::size_t i = 0; i < a.conditions.size() && i < b.conditions.size(); ++i) {
      const ConditionResult& ca = a.conditions[i];
      const ConditionResult& cb = b.conditions[i];
      const std::string cond = ca.label.empty() ? "-" : paper_s.study.sweep_key + "=" + ca.label;
      const auto row = [&](const char* scheme, const ConditionResult* num, const ConditionResult* den) {
        table << "| " << paper_s.name << " | " << cond << " | " << scheme;
        csv << paper_s.name << "," << cond << "," << scheme;
        nlohmann::json jr = {{"scenario", paper_s.name}, {"condition", cond}, {"scheme", scheme}};
        for (const char* m : kMetrics) {
          const double x = den != nullptr ? metric_mean(*num, m) / metric_mean(*den, m) : metric_mean(*num, m);
          jr[m] = std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
          csv << "," << (std::isfinite(x) ? "" : "nan");
          if (std::isfinite(x)) csv << x;
          if (den != nullptr) {
            table << " | " << fmt(x, 3);
          } else {
            const bool um = std::string(m) == "true_max_error_m";
            table << " | " << fmt(um ? x * 1e6 : x, um ? 1 : 3);
          }
        }
        table << " |\n";
        csv << "\n";
        js["rows"].push_back(jr);
      };
      row("paper", &ca, nullptr);
      row("compensated", &cb, nullptr);
      row("ratio new/paper", &cb, &ca);
    }
  }
  out << table.str();
  md << "# vfsim compare: the paper's vision scheme vs latency compensation + curvature feed-forward\n\n"
     << table.str();
  std::ofstream(out_dir + "/compare.json") << js.dump(2) << "\n";
  std::ofstream(out_dir + "/compare.csv") << csv.str();
  progress.finish("wrote " + out_dir + "/compare.md, compare.json, compare.csv");
  return 0;
}

}  // namespace vfsim::world
