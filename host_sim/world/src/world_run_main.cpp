// vfsim_world: `run` and `paper` of the simulated world as a stand-alone tool,
// the same functions `vfsim run` and `vfsim paper` call.
#include "vfsim/world/commands.hpp"

#include <vf/cli_parse.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"vfsim_world: run scenarios of the simulated world"};
  app.require_subcommand(1);
  std::string scenario, out_dir = "out/run", paper_out = "out/paper", scenario_dir;
  int threads = 0;
  bool no_plots = false;
  CLI::App* run = app.add_subcommand("run", "Run SCENARIO.toml; write trace.csv, summary.json and plots to --out");
  run->add_option("scenario", scenario, "Scenario file")->required();
  run->add_option("--out", out_dir, "Output directory");
  run->add_option("--threads", threads, "Worker threads (default: one per core)");
  run->add_flag("--no-plots", no_plots, "Skip the PNG plots");
  CLI::App* paper = app.add_subcommand("paper", "Run every scenario; write report.md and results.json to --out");
  paper->add_option("--out", paper_out, "Output directory");
  paper->add_option("--scenarios", scenario_dir, "Scenario directory (default: host_sim/scenarios)");
  paper->add_option("--threads", threads, "Worker threads (default: one per core)");
  paper->add_flag("--no-plots", no_plots, "Skip the PNG plots");
  VF_CLI_PARSE(app, argc, argv)
  if (run->parsed()) {
    vfsim::world::RunCommandOptions o;
    o.threads = threads;
    o.plots = !no_plots;
    return vfsim::world::run_command(scenario, out_dir, o, std::cout, std::cerr);
  }
  vfsim::world::PaperCommandOptions o;
  o.scenario_dir = scenario_dir;
  o.threads = threads;
  o.plots = !no_plots;
  return vfsim::world::paper_command(paper_out, o, std::cout, std::cerr);
}
