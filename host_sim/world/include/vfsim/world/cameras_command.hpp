#pragma once
// vfsim cameras --out DIR: the robot-only baselines of III-B (1 mm/s,
// 10 mm/s, off-path, micro), each run with camera = "model" and with
// camera = "image", beside the paper's numbers; prints the table and writes
// DIR/cameras.md. Returns 0, 1 when a run did not complete its task, 2 on a
// bad scenario or an unwritable DIR.
#include <ostream>
#include <string>

namespace vfsim::world {

struct CamerasCommandOptions {
  std::string scenario_dir;  // empty: the shipped host_sim/scenarios
  int threads = 0;           // 0: one per core
};

int cameras_command(const std::string& out_dir, const CamerasCommandOptions& opt, std::ostream& out,
                    std::ostream& err);

}  // namespace vfsim::world
