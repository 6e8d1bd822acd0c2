// libFuzzer: vflink's input parsers (host_sim/vflink/input.hpp), the code
// vflink itself runs. The first byte picks one, the rest is its text:
//   0  a float option (parse_finite_float): accepted means finite, and the
//      shortest text of the value reads back to the same bits;
//   1  an integer option (parse_integer) in a range from the next bytes:
//      accepted means inside it, and its decimal text reads back the same;
//   2  a path CSV (read_path_csv): it returns finite vertices or throws
//      CsvError, and the vertices written back as CSV read back the same;
//   3  a task size (check_task_size): refused exactly when it does not fit.
// Anything else aborts (a finding).
#include "csv.hpp"
#include "input.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

void fuzz_float(const std::string& text) {
  float v = 0;
  if (!vflink::parse_finite_float("--x", text, &v).empty()) return;
  check(std::isfinite(v));
  float back = 0;
  check(vflink::parse_finite_float("--x", vfsim::format_real(v), &back).empty());
  check(std::memcmp(&v, &back, sizeof v) == 0);
}

void fuzz_integer(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return;
  const long long min = static_cast<std::int8_t>(data[0]) * 1000LL;
  const long long max = min + data[1] * 100000LL;
  const std::string text(reinterpret_cast<const char*>(data + 2), size - 2);
  long long v = 0;
  if (!vflink::parse_integer("--n", text, min, max, &v).empty()) return;
  check(v >= min && v <= max);
  long long back = 0;
  check(vflink::parse_integer("--n", std::to_string(v), min, max, &back).empty() && back == v);
}

void fuzz_csv(const std::string& text) {
  std::vector<std::array<float, 3>> path;
  try {
    std::istringstream in(text);
    path = vflink::read_path_csv(in, "fuzz.csv");
  } catch (const vfsim::CsvError&) {
    return;
  }
  std::string out = "x,y,z\n";
  for (const std::array<float, 3>& v : path) {
    for (float x : v) check(std::isfinite(x));
    out += vfsim::format_real(v[0]) + "," + vfsim::format_real(v[1]) + "," + vfsim::format_real(v[2]) + "\n";
  }
  std::istringstream again(out);
  const std::vector<std::array<float, 3>> back = vflink::read_path_csv(again, "again.csv");
  check(back.size() == path.size());
  for (std::size_t i = 0; i < path.size(); ++i) check(std::memcmp(back[i].data(), path[i].data(), 12) == 0);
}

void fuzz_task_size(const std::uint8_t* data, std::size_t size) {
  std::uint64_t n = 0;
  std::memcpy(&n, data, size < sizeof n ? size : sizeof n);
  const std::size_t segments = size > 8 ? data[8] : 1;
  const std::size_t vertices = static_cast<std::size_t>(n >> (n % 48));
  const bool fits = segments >= 1 && segments <= vf::protocol::kMaxTaskSegments && vertices <= 65535;
  check(vflink::check_task_size(segments, vertices).empty() == fits);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 4) {
    case 0: fuzz_float(text); break;
    case 1: fuzz_integer(data + 1, size - 1); break;
    case 2: fuzz_csv(text); break;
    default: fuzz_task_size(data + 1, size - 1); break;
  }
  return 0;
}
