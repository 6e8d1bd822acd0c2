// vfsim_faults: runs fault scenarios in process and prints what happened
// against each pass criterion. Exit status 1 when a scenario fails.
//   vfsim_faults host_sim/scenarios/faults/*.toml
#include "toml_reader.hpp"
#include "vf/safety/faults.hpp"
#include "vfsim/faults/scenario.hpp"

#include <cstdio>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: vfsim_faults SCENARIO.toml...\n");
    return 2;
  }
  int failed = 0;
  for (int i = 1; i < argc; ++i) {
    try {
      const vfsim::faults::FaultScenario s = vfsim::faults::load_fault_scenario(argv[i]);
      const vfsim::faults::FaultRunResult r = vfsim::faults::run_fault_scenario(s);
      std::string latched;
      for (std::size_t b = 0; b < vf::safety::kFaultCount; ++b) {
        if ((r.latched & (1U << b)) != 0) latched += std::string(latched.empty() ? "" : ",") + vf::safety::fault_name(b);
      }
      const double report_s = r.first_report_tick < 0 ? -1.0
                                                      : static_cast<double>(r.first_report_tick - r.fault_start_tick) / s.rate_hz;
      std::printf("%-28s %s  latched=[%s] reaction=%s report_after_s=%.4f speed_after_stop=%.6f path_error=%.6f "
                  "telemetry=%u gaps=%u reports=%u\n",
                  s.name.c_str(), r.passed ? "PASS" : "FAIL", latched.c_str(),
                  vf::safety::reaction_name(static_cast<vf::safety::Reaction>(r.final_reaction)), report_s,
                  r.max_speed_after_stop_mps, r.max_path_error_m, r.telemetry_frames, r.telemetry_gaps, r.reports);
      for (const auto& [code, tick] : r.report_list) {
        std::printf("    report %s at tick %u\n", vf::safety::fault_name(code), tick);
      }
      for (const std::string& f : r.failures) std::printf("    %s\n", f.c_str());
      if (!r.passed) ++failed;
    } catch (const vfsim::ConfigError& e) {
      std::printf("%s\n", e.what());
      ++failed;
    }
  }
  return failed == 0 ? 0 : 1;
}
