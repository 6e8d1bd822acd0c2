// libFuzzer: vftrack's --world-stdin reader (host_sim/vftrack/input.hpp),
// the code vftrack itself runs. The input is a stream of lines as the
// simulator would write them: each is read whole (read_line keeps at most
// kMaxWorldLine + 1 characters) and parsed; an accepted line has finite
// numbers, and printed again (tick in decimal, the numbers as hex floats,
// as vfsim writes them) it parses back to the same values, bit for bit.
// Anything else aborts (a finding).
#include "input.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::FILE* in = fmemopen(const_cast<std::uint8_t*>(data), size, "r");
  if (in == nullptr) return 0;
  std::string line;
  std::size_t lines = 0;
  while (vftrack::read_line(in, &line)) {
    check(++lines <= size);
    check(line.size() <= vftrack::kMaxWorldLine + 1);
    vftrack::WorldLine w;
    if (!vftrack::parse_world_line(line, &w).empty()) continue;
    check(std::isfinite(w.t_s) && std::isfinite(w.tip_m[0]) && std::isfinite(w.tip_m[1]) &&
          std::isfinite(w.tip_m[2]));
    char text[256];
    std::snprintf(text, sizeof text, "%u %a %a %a %a", static_cast<unsigned>(w.tick), w.t_s, w.tip_m[0], w.tip_m[1],
                  w.tip_m[2]);
    vftrack::WorldLine back;
    check(vftrack::parse_world_line(text, &back).empty());
    check(back.tick == w.tick && std::memcmp(&back.t_s, &w.t_s, sizeof w.t_s) == 0 &&
          std::memcmp(back.tip_m, w.tip_m, sizeof w.tip_m) == 0);
  }
  std::fclose(in);
  return 0;
}
