#include "vfsim/world/commands.hpp"

#include "toml_reader.hpp"
#include "vfsim/world/hil.hpp"
#include "vfsim/world/outputs.hpp"
#include "vfsim/world/progress.hpp"
#include "vfsim/world/tracker_process.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

namespace vfsim::world {

namespace {

// Removes the trace files of `out_dir` (trace.csv and its per-run parts)
// and, when `remove_dir`, the folder itself if nothing else is in it.
void discard_trace(const std::string& out_dir, bool remove_dir) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(out_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("trace.csv", 0) == 0) std::filesystem::remove(entry.path(), ec);
  }
  if (remove_dir) std::filesystem::remove(out_dir, ec);  // fails, as wanted, when not empty
}

}  // namespace

int run_command(const std::string& scenario_path, const std::string& out_dir, const RunCommandOptions& opt,
                std::ostream& out, std::ostream& err) {
  const std::string command = opt.hil != nullptr ? "vfsim hil" : "vfsim run";
  Scenario s;
  try {
    s = load_scenario(scenario_path);
  } catch (const ConfigError& e) {
    err << command << ": " << e.what() << "\n";
    return 2;
  }
  // Refused before anything is written.
  if (const std::string problem = trace_size_problem(s); !problem.empty()) {
    err << command << ": " << problem << "\n";
    return 2;
  }
  std::error_code ec;
  const bool out_dir_existed = std::filesystem::exists(out_dir, ec);
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    err << command << ": cannot create output directory " << out_dir << ": " << ec.message() << "\n";
    return 2;
  }
  const int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Progress progress(err, command, isatty(STDERR_FILENO) != 0, opt.progress);
  // Without a terminal a line at most every 2 s: a study has up to hundreds of runs.
  progress.set_min_line_interval(2.0);
  const auto run_started = std::chrono::steady_clock::now();
  auto on_run = [&](int done, int total) {
    (void)done;
    (void)total;
    progress.done(s.name, std::chrono::duration<double>(std::chrono::steady_clock::now() - run_started).count(),
                  "elapsed");
  };
  RunOptions run_options;
  int run_threads = threads;
  if (!opt.vftrack.empty()) {
    const std::string problem = tracker_process_problem(s);
    if (!problem.empty()) {
      err << command << ": " << s.file << ": --tracker process: " << problem << "\n";
      return 2;
    }
    run_options.tracker_vftrack = opt.vftrack;
  }
  if (opt.hil != nullptr) {
    // One firmware: the runs take turns, each with a fresh session.
    const HilOptions hil = *opt.hil;
    const std::string log = out_dir + "/firmware.log";
    const std::string stream = out_dir + "/host_link.bin";
    run_options.make_controller = [hil, log, stream](const ControllerSpec& c, const Scenario& sc) {
      HilOptions o = hil;
      if (o.log_path.empty()) o.log_path = log;
      if (o.host_stream_path.empty()) o.host_stream_path = stream;
      return std::unique_ptr<ControllerUnderTest>(std::make_unique<HilController>(c, sc.tick_hz, sc.tare_s, o));
    };
    run_options.keep_partial_on_error = true;
    run_threads = 1;
  }
  // Ctrl-C ends each run where it is, with its trace and summary written.
  catch_interrupts();
  run_options.trace_csv = out_dir + "/trace.csv";
  StudyResult study;
  int runs_total = 0;
  {
    const std::size_t conditions = s.study.sweep_key.empty() ? 1 : s.study.sweep_values.size();
    runs_total = static_cast<int>(conditions) * s.study.subjects * s.study.trials;
  }
  progress.phase("runs", runs_total);
  try {
    study = run_study(s, run_options, run_threads, on_run);
  } catch (const std::runtime_error& e) {
    // A configuration the controller refuses, or a HIL target that could
    // not start (no firmware, QEMU missing, ...): no run happened, so no
    // trace is left behind, nor the folder when this command made it (a
    // firmware log stays, with the folder).
    progress.finish("stopped");
    err << command << ": " << e.what() << "\n";
    discard_trace(out_dir, !out_dir_existed);
    return 2;
  }
  remove_plots(out_dir);
  {
    std::ofstream f(out_dir + "/summary.json");
    write_summary_json(f, s, study);
  }
  int failed = 0;
  for (const auto& c : study.conditions)
    for (const auto& r : c.runs)
      if (!r.metrics.completed) {
        ++failed;
        if (failed <= 5)
          err << command << ": " << s.name << (c.label.empty() ? "" : " [" + c.label + "]")
              << " subject " << r.subject << " trial " << r.trial << " failed after " << r.metrics.time_s
              << " s: " << r.metrics.failure << " (trace written up to that point)\n";
      }
  if (interrupted()) err << command << ": interrupted: " << out_dir << " has the trace and summary up to then\n";
  double plot_s = 0;
  if (s.output.plots && opt.plots && !interrupted()) {
    progress.phase("plots", 1);
    const auto t0 = std::chrono::steady_clock::now();
    std::string why;
    const bool drawn = render_plots(out_dir, &why);
    plot_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.done(s.name, plot_s, drawn ? "" : why);
    if (!drawn) err << command << ": " << why << "\n";
  }
  progress.finish();
  out << s.name << ": " << study.simulated_s << " simulated s in " << progress.elapsed_s() << " wall s (runs "
      << study.wall_s << " s, plots " << plot_s << " s)\n";
  for (const auto& c : study.conditions) {
    out << "  " << (c.label.empty() ? "run" : s.study.sweep_key + " = " + c.label) << ": " << completed_runs(c) << "/" << c.runs.size() << " completed, mean error "
        << format_metric(c.mean.at("mean_error_px")) << " px, time " << format_metric(c.mean.at("time_s")) << " s";
    if (s.task.kind == TaskSpec::Kind::Avoid) out << ", avoidance " << format_metric(c.mean.at("avoidance_time_s")) << " s";
    out << "\n";
  }
  out << "  wrote " << out_dir << "/trace.csv, summary.json" << (plot_s > 0 ? ", plots" : "") << "\n";
  return failed > 0 ? 1 : 0;
}

}  // namespace vfsim::world
