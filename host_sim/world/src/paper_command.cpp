#include "vfsim/world/commands.hpp"

#include "toml_reader.hpp"
#include "vfsim/world/outputs.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

namespace vfsim::world {

namespace {

struct Experiment {
  Scenario scenario;
  StudyResult study;
  std::string dir;
};

std::string fmt(double x, int precision = 3) { return format_metric(x, precision); }

// The metrics a scenario's paper rows compare, in a fixed order.
std::vector<std::string> compared_metrics(const Scenario& s) {
  std::vector<std::string> out;
  for (const std::string& m : known_metrics())
    for (const PaperRow& r : s.paper)
      if (r.metrics.count(m) != 0 && std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  return out;
}

const ConditionResult* find_condition(const StudyResult& st, const std::string& label) {
  for (const auto& c : st.conditions)
    if (c.label == label) return &c;
  if (label.empty() && !st.conditions.empty()) return &st.conditions.front();
  // Numeric match ("0" vs "0.0").
  char* end = nullptr;
  const double v = std::strtod(label.c_str(), &end);
  for (const auto& c : st.conditions)
    if (end != label.c_str() && std::fabs(c.value - v) < 1e-12) return &c;
  return nullptr;
}

void table(std::ostream& out, const Experiment& e, bool markdown) {
  const Scenario& s = e.scenario;
  const std::vector<std::string> metrics = compared_metrics(s);
  std::vector<std::string> head = {s.study.sweep_key.empty() ? "run" : s.study.sweep_key};
  for (const auto& m : metrics) {
    head.push_back(m + " paper");
    head.push_back(m + " sim");
  }
  std::vector<std::vector<std::string>> rows;
  for (const PaperRow& pr : s.paper) {
    std::vector<std::string> row = {pr.condition.empty() ? "-" : pr.condition};
    const ConditionResult* c = find_condition(e.study, pr.condition);
    for (const auto& m : metrics) {
      row.push_back(pr.metrics.count(m) ? fmt(pr.metrics.at(m)) : "-");
      row.push_back(c != nullptr ? fmt(c->mean.at(m)) : "-");
    }
    rows.push_back(row);
  }
  if (markdown) {
    out << "|";
    for (const auto& h : head) out << " " << h << " |";
    out << "\n|";
    for (std::size_t i = 0; i < head.size(); ++i) out << "---|";
    out << "\n";
    for (const auto& r : rows) {
      out << "|";
      for (const auto& cell : r) out << " " << cell << " |";
      out << "\n";
    }
  } else {
    std::vector<std::size_t> w(head.size());
    for (std::size_t i = 0; i < head.size(); ++i) {
      w[i] = head[i].size();
      for (const auto& r : rows) w[i] = std::max(w[i], r[i].size());
    }
    for (std::size_t i = 0; i < head.size(); ++i) out << std::setw(static_cast<int>(w[i]) + 2) << head[i];
    out << "\n";
    for (const auto& r : rows) {
      for (std::size_t i = 0; i < r.size(); ++i) out << std::setw(static_cast<int>(w[i]) + 2) << r[i];
      out << "\n";
    }
  }
}

// Whether the simulation orders the conditions as the paper does, metric by
// metric: the simulated operator cannot reproduce the human numbers, so the
// order is what the report must state, and state as it came out.
void ordering(std::ostream& out, const Experiment& e, const char* bullet) {
  for (const auto& m : compared_metrics(e.scenario)) {
    struct Cell {
      std::string label;
      double paper, sim;
    };
    std::vector<Cell> cells;
    for (const PaperRow& pr : e.scenario.paper) {
      const ConditionResult* c = find_condition(e.study, pr.condition);
      // A condition with no data for the metric has no place in the order.
      if (pr.metrics.count(m) == 0 || c == nullptr || c->mean.count(m) == 0 || !std::isfinite(c->mean.at(m))) continue;
      cells.push_back({pr.condition.empty() ? "-" : pr.condition, pr.metrics.at(m), c->mean.at(m)});
    }
    if (cells.size() < 2) continue;
    auto order = [&](double Cell::*key) {
      std::vector<std::size_t> idx(cells.size());
      for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
      std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return cells[a].*key < cells[b].*key; });
      return idx;
    };
    const std::vector<std::size_t> by_paper = order(&Cell::paper);
    const std::vector<std::size_t> by_sim = order(&Cell::sim);
    auto text = [&](const std::vector<std::size_t>& idx) {
      std::string t;
      for (std::size_t i = 0; i < idx.size(); ++i) t += (i ? " < " : "") + cells[idx[i]].label;
      return t;
    };
    const bool lowest = by_paper.front() == by_sim.front();
    out << bullet << "ordering of " << m << " (" << e.scenario.study.sweep_key << "): paper " << text(by_paper) << "; sim "
        << text(by_sim) << ": " << (by_paper == by_sim ? "same order" : lowest ? "same lowest, other order differs"
                                                                                : "DIFFERENT lowest")
        << "\n";
  }
}

}  // namespace

int paper_command(const std::string& out_dir, const PaperCommandOptions& opt, std::ostream& out, std::ostream& err) {
  const std::string dir = opt.scenario_dir.empty() ? std::string(VFSIM_SCENARIO_DIR) : opt.scenario_dir;
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (entry.path().extension() == ".toml") files.push_back(entry.path().string());
  if (ec || files.empty()) {
    err << "vfsim paper: no scenarios (*.toml) in " << dir << (ec ? ": " + ec.message() : "") << "\n";
    return 2;
  }
  std::sort(files.begin(), files.end());
  std::vector<Experiment> exps;
  for (const auto& f : files) {
    try {
      exps.push_back({load_scenario(f), {}, ""});
    } catch (const ConfigError& e) {
      err << "vfsim paper: " << e.what() << "\n";
      return 2;
    }
  }
  // Each scenario's name is its directory and its key in results.json.
  std::map<std::string, std::string> file_of_name;
  for (const Experiment& e : exps) {
    const auto [it, fresh] = file_of_name.emplace(e.scenario.name, e.scenario.file);
    if (!fresh) {
      err << "vfsim paper: " << e.scenario.file << ": [scenario] name = \"" << e.scenario.name
          << "\" is also the name of " << it->second << " (each needs its own directory and results.json key)\n";
      return 2;
    }
    if (const std::string problem = trace_size_problem(e.scenario); !problem.empty()) {
      err << "vfsim paper: " << problem << "\n";
      return 2;
    }
  }
  for (Experiment& e : exps) {
    e.dir = out_dir + "/" + e.scenario.name;
    std::filesystem::create_directories(e.dir, ec);
    if (ec) {
      err << "vfsim paper: cannot create " << e.dir << ": " << ec.message() << "\n";
      return 2;
    }
  }
  auto run_options = [](const Experiment& e) {
    RunOptions o;
    o.trace_csv = e.dir + "/trace.csv";
    return o;
  };
  const int cores = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const bool bar = opt.progress && isatty(STDERR_FILENO) != 0;
  // Studies spread their runs over the cores; the single runs share a pool.
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{0};
  std::mutex io;
  auto report_progress = [&](const std::string& name) {
    const int d = ++finished;
    if (!bar) return;
    std::lock_guard<std::mutex> lock(io);
    err << "\r[" << d << "/" << exps.size() << "] " << std::left << std::setw(40) << name << std::flush;
    if (static_cast<std::size_t>(d) == exps.size()) err << "\n";
  };
  // The first error of a study (a controller that cannot be made, a trace
  // that cannot be written) ends the report, named; the other workers stop
  // taking experiments.
  std::string error;
  auto run_one = [&](Experiment& e, int threads) {
    try {
      e.study = run_study(e.scenario, run_options(e), threads);
      report_progress(e.scenario.name);
    } catch (const std::exception& ex) {
      std::lock_guard<std::mutex> lock(io);
      if (error.empty()) error = e.scenario.name + ": " + ex.what();
      next = exps.size();
    }
  };
  for (auto& e : exps)
    if (e.scenario.study.active() && error.empty()) run_one(e, cores);
  auto worker = [&]() {
    for (std::size_t i = next++; i < exps.size(); i = next++) {
      if (exps[i].scenario.study.active()) continue;
      run_one(exps[i], 1);
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < cores; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!error.empty()) {
    err << "vfsim paper: " << error << " (the report is not written)\n";
    return 1;
  }

  int failed_runs = 0;
  for (auto& e : exps) {
    std::ofstream f(e.dir + "/summary.json");
    write_summary_json(f, e.scenario, e.study);
    for (const auto& c : e.study.conditions)
      for (const auto& r : c.runs) failed_runs += r.metrics.completed ? 0 : 1;
  }
  if (opt.plots) {
    // Plotting is the slow part of the report; one python per core.
    std::atomic<std::size_t> np{0};
    std::vector<std::thread> plotters;
    for (int i = 0; i < cores; ++i)
      plotters.emplace_back([&]() {
        for (std::size_t j = np++; j < exps.size(); j = np++) {
          if (!exps[j].scenario.output.plots) continue;
          std::string why;
          if (!render_plots(exps[j].dir, &why)) {
            std::lock_guard<std::mutex> lock(io);
            err << "vfsim paper: " << exps[j].scenario.name << ": " << why << "\n";
          }
        }
      });
    for (auto& t : plotters) t.join();
  }

  // The terminal table, report.md and results.json.
  std::ofstream md(out_dir + "/report.md");
  md << "# vfcore host simulation of Bettini et al. (2004), Section III\n\n"
     << "Every experiment of Section III as a scenario (host_sim/scenarios/), run in the simulated world of "
        "docs/world-models.md. The robot-only baselines depend only on the robot, camera and tracker models; "
        "the user studies depend on a simulated operator, which cannot reproduce human numbers exactly. What "
        "the simulation must reproduce is the paper's ordering: lower c_tau gives lower error; the hard fixture "
        "is fastest to a target; only a soft fixture lets the user leave the path around the obstacle.\n\n"
     << "Controller: the firmware's own control tick (vf::runtime::Runtime) through the world's HAL drivers, "
        "with measurements and commands as protocol frames on an in-process serial link (a scenario can pick "
        "`loop = \"interim\"` for the stand-in loop). Under each table, \"ordering\" compares the order of the "
        "conditions in the paper and in the simulation, metric by metric, as they came out. Table VI runs with "
        "the III-A speed reduction off inside S for the hard and free schemes too: the paper's 0.72 s for the "
        "last 1 mm is not reachable with it on (docs/fixture-format.md, \"The velocity reduction inside "
        "S\").\n\n";
  std::ofstream js(out_dir + "/results.json");
  js << "{\n";
  for (std::size_t i = 0; i < exps.size(); ++i) {
    const Experiment& e = exps[i];
    out << "\n== " << e.scenario.name << " (" << e.scenario.paper_section << ") ==\n";
    if (!e.scenario.description.empty()) out << e.scenario.description << "\n";
    if (!e.scenario.paper.empty()) {
      table(out, e, false);
      ordering(out, e, "");
    }
    md << "## " << e.scenario.name << " (" << e.scenario.paper_section << ")\n\n" << e.scenario.description << "\n\n";
    if (!e.scenario.paper.empty()) {
      table(md, e, true);
      md << "\n";
      ordering(md, e, "- ");
    }
    for (const auto& t : e.study.ttests) {
      if (t.metric == "mean_error_px" || t.metric == "time_s" || t.metric == "avoidance_time_s") {
        md << (&t == &e.study.ttests.front() ? "\nt-tests (subjects' averages, pooled variance, one-sided):\n\n| "
                                                 "c_tau | metric | t | dof | p |\n|---|---|---|---|---|\n"
                                              : "");
        md << "| " << t.a << " vs " << t.b << " | " << t.metric << " | " << fmt(t.t) << " | " << fmt(t.dof, 0)
           << " | " << fmt(t.p_one_sided) << " |\n";
      }
    }
    md << "\n";
    for (const char* png : {"error.png", "trajectory.png", "profiles.png"})
      if (std::filesystem::exists(e.dir + "/" + png)) md << "![" << png << "](" << e.scenario.name << "/" << png << ")\n";
    md << "\n";
    js << "  " << json_string(e.scenario.name) << ": {";
    for (std::size_t c = 0; c < e.study.conditions.size(); ++c) {
      const ConditionResult& cr = e.study.conditions[c];
      js << (c ? ", " : "") << json_string(cr.label.empty() ? "run" : cr.label) << ": {";
      bool first = true;
      for (const auto& [k, v] : cr.mean) {
        js << (first ? "" : ", ") << json_string(k) << ": " << (std::isfinite(v) ? fmt(v, 6) : "null");
        first = false;
      }
      js << "}";
    }
    js << "}" << (i + 1 < exps.size() ? "," : "") << "\n";
  }
  js << "}\n";
  out << "\nwrote " << out_dir << "/report.md, results.json";
  if (failed_runs > 0) out << " (" << failed_runs << " runs did not complete their task; see the summaries)";
  out << "\n";
  return 0;
}

}  // namespace vfsim::world
