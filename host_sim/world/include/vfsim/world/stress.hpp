#pragma once
// vfsim stress: random tasks in the closed loop, each checked against the
// invariants of docs/stress.md.
//
// Every case is a scenario file (TOML text, docs/scenario-format.md) drawn
// from (seed, index): a path (a polyline with turns of 0 to 175 degrees, a
// hairpin, an inward spiral or a sine), a fixture (curve, tube, cone,
// curve_then_target, tube_then_cone) with c_tau drawn from [0, 1], and an
// operator (the human model, or the autonomous one for follow tasks). The
// helix family (make_helix_stress_case, its own index space, so that every
// planar case is drawn as it always was) is the 3-D one: a tube, a cone or
// the chained tube then cone about a helix, [robot] planar = false, with the
// autonomous operator. The case runs as `vfsim run` would run that file; a
// failing case's file is written to DIR/failures/, so that `vfsim run`
// replays it.
#include "vfsim/world/runner.hpp"

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace vfsim::world {

struct StressCase {
  std::uint64_t index = 0;
  std::uint64_t seed = 0;  // the scenario's own seed (derived from the run's seed and the index)
  std::string name;        // stress_<seed>_<index>, stress_<seed>_h<index> for a helix
  std::string family;      // polyline, hairpin, spiral, sine, helix
  std::string fixture;     // as [controller] fixture
  std::string op;          // human, autonomous
  double c_tau = 0;
  std::string toml;        // the scenario file
};

// The case `index` of a stress run with seed `seed` (deterministic).
StressCase make_stress_case(std::uint64_t seed, std::uint64_t index);
// The helix case `index` of a stress run with seed `seed` (deterministic).
StressCase make_helix_stress_case(std::uint64_t seed, std::uint64_t index);

struct StressVerdict {
  bool passed = true;
  std::string invariant;  // the first one broken: completes, no_fault, no_exit, target, error_bound
  std::string detail;
  double error_bound_m = 0;
};

// The invariants of docs/stress.md for one run of `s`.
StressVerdict check_invariants(const Scenario& s, const RunMetrics& m);

// The error bound of a follow task, m (docs/stress.md, "Error bounds").
double stress_error_bound_m(const Scenario& s);

struct StressCommandOptions {
  int count = 200;        // planar cases 0 .. count-1
  int helix_count = -1;   // helix cases 0 .. helix_count-1; -1: count / 5
  std::uint64_t seed = 1;
  int threads = 0;  // 0: one per core
  int max_failures = 0;  // exit 0 while the failures are at most this many
};

// vfsim stress --count N [--helix-count M] --seed S --out DIR: N planar and M
// helix tasks (M = N / 5 by default); DIR/failures.md (the table),
// DIR/stress.json, DIR/failures/<name>.toml. One line per finished task on
// `err`. Returns 0 with at most max_failures failures, 1 with more, 2 on a
// usage error or an unwritable DIR.
int stress_command(const std::string& out_dir, const StressCommandOptions& opt, std::ostream& out,
                   std::ostream& err);

}  // namespace vfsim::world
