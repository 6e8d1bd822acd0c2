// Simulated seconds per wall second of a scenario's study on one core
// (docs/benchmarks.md): vfsim_world_bench host_sim/scenarios/table1_user_study.toml
#include "toml_reader.hpp"
#include "vfsim/world/runner.hpp"

#include <vf/cli_parse.hpp>

#include <ctime>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"Benchmark the simulated world: simulated seconds per wall second"};
  std::string scenario;
  int threads = 1;
  app.add_option("scenario", scenario, "Scenario file")->required();
  app.add_option("--threads", threads, "Worker threads (the benchmark figure is for 1)");
  VF_CLI_PARSE(app, argc, argv)
  try {
    const vfsim::world::Scenario s = vfsim::world::load_scenario(scenario);
    vfsim::world::RunOptions opt;
    opt.record_trace = false;
    opt.hash_trace = false;
    const std::clock_t cpu0 = std::clock();
    const vfsim::world::StudyResult r = vfsim::world::run_study(s, opt, threads);
    // CPU time too: on a shared machine the wall-clock figure includes waiting.
    const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    std::size_t runs = 0;
    for (const auto& c : r.conditions) runs += c.runs.size();
    std::cout << s.name << ": " << runs << " runs, " << r.simulated_s << " simulated s at " << s.tick_hz
              << " Hz in " << r.wall_s << " wall s on " << threads << " thread(s): " << r.simulated_s / r.wall_s
              << "x real time (" << r.simulated_s / cpu_s << "x per CPU second, " << cpu_s << " CPU s)\n";
  } catch (const vfsim::ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}
