#pragma once
// Fault scenarios (host_sim/scenarios/faults/*.toml, format in
// docs/safety.md, "Fault scenarios"): the whole runtime (vf::runtime::Runtime)
// runs in process against a simulated Cartesian stage, an operator pushing
// the handle, and a tracker streaming measurements of a straight path over
// the host link; one fault is injected through the wrappers of
// injectors.hpp, and the pass criteria are checked on the plant and on the
// frames the controller sent back.
#include "vfsim/faults/injectors.hpp"

#include <string>
#include <vector>

namespace vfsim::faults {

enum class FaultChannel : std::uint8_t { None, Encoders, Force, Vision, Link };

struct FaultScenario {
  std::string name;
  std::string description;
  double duration_s = 1.0;
  double rate_hz = 1000;
  std::string vision_mode = "paper";     // "off" or "paper"
  double vision_rate_hz = 30;
  std::string vision_safe_mode = "stop"; // "stop" or "isotropic-slow"
  double c = 0.005;                      // (m/s)/N
  double c_tau = 0.0;                    // hard fixture by default
  double k_d = 300;                      // 1/m
  double operator_force_n[3] = {1.0, 0.2, 0.0};
  double operator_start_s = 0.2;         // after the tare
  FaultChannel channel = FaultChannel::None;
  ChannelFault fault;                    // start_tick in ticks (encoders, force) or frames (vision)
  double fault_start_s = 0.5;
  LinkFaultConfig link;
  std::uint64_t seed = 1;
  // Pass criteria (negative: not checked).
  std::string expect_fault;              // a FaultReport with this fault name; "" none expected
  std::string expect_reaction;           // "hold", "disable", "isotropic-slow", ""
  double report_within_s = -1;           // the FaultReport's tick, after the fault starts
  double stop_within_s = -1;             // plant |v| < stop_speed_mps from then to the end
  double stop_speed_mps = 1e-4;          // 0.1 mm/s
  double max_path_error_m = -1;          // |y| of the tool never above (a hard fixture held)
  bool expect_no_fault = false;          // nothing latched during the whole run
  bool expect_no_telemetry_lost = true;  // telemetry ticks contiguous, nothing dropped on send
};

// Reads a scenario file; throws vfsim::ConfigError naming the file, line,
// key and problem.
FaultScenario load_fault_scenario(const std::string& path);

struct FaultRunResult {
  bool passed = true;
  std::vector<std::string> failures;   // one line per unmet criterion
  std::uint32_t fault_start_tick = 0;
  std::int64_t first_report_tick = -1; // of the expected fault
  std::uint32_t latched = 0;           // at the end
  double max_speed_after_stop_mps = 0;
  double max_path_error_m = 0;
  std::uint32_t telemetry_frames = 0;
  std::uint32_t telemetry_gaps = 0;
  std::uint32_t reports = 0;
  std::vector<std::pair<std::uint16_t, std::uint32_t>> report_list;  // (code, tick) of every FaultReport
  std::uint8_t final_reaction = 0;
  LinkFaultCounters link;
};

FaultRunResult run_fault_scenario(const FaultScenario& s);

}  // namespace vfsim::faults
