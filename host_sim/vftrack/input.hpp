#pragma once
// vftrack's line parser for --world-stdin, in a library of its own so that
// vftrack and its libFuzzer harness (tests/fuzz/fuzz_vftrack_lines.cpp) run
// the same code.
#include <cstdint>
#include <cstdio>
#include <string>

namespace vftrack {

// One --world-stdin line (docs/vftrack.md, "Lock-step"): "TICK T_S X Y Z",
// the Telemetry's tick, the world's time (s) and the true tool tip (m).
struct WorldLine {
  std::uint32_t tick = 0;
  double t_s = 0;
  double tip_m[3] = {0, 0, 0};
};

// The longest line accepted; a longer one is read whole and refused.
constexpr std::size_t kMaxWorldLine = 256;

// Parses one line (without its '\n'): a decimal tick in [0, 2^32), then four
// finite numbers in any strtod form (vfsim writes hex floats), separated by
// blanks, nothing after them. "" when good, else what is wrong.
std::string parse_world_line(const std::string& line, WorldLine* out);

// Reads one line from `in`, whole, however long (only kMaxWorldLine + 1
// characters are kept, so a longer one fails parse_world_line). False at the
// end of input with nothing read.
bool read_line(std::FILE* in, std::string* line);

}  // namespace vftrack
