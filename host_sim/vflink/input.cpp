#include "input.hpp"

#include "csv.hpp"

#include <charconv>
#include <cmath>
#include <limits>

namespace vflink {

std::string parse_finite_float(const std::string& option, const std::string& text, float* value) {
  float v = 0;
  if (!vfsim::parse_real(text, &v))
    return option + " '" + text + "' is not a number in single precision range (|x| < 3.4e38)";
  if (!std::isfinite(v)) return option + " '" + text + "' is not finite";
  *value = v;
  return "";
}

std::string parse_integer(const std::string& option, const std::string& text, long long min, long long max,
                          long long* value) {
  const std::string range = " (an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "])";
  long long v = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const auto res = std::from_chars(first, last, v);
  if (text.empty() || res.ec == std::errc::invalid_argument || res.ptr != last)
    return option + " '" + text + "' is not a decimal integer" + range;
  if (res.ec == std::errc::result_out_of_range || v < min || v > max)
    return option + " '" + text + "' is out of range" + range;
  *value = v;
  return "";
}

std::vector<std::array<float, 3>> read_path_csv(std::istream& in, const std::string& name) {
  std::vector<std::array<float, 3>> vertices;
  for (const std::vector<vf::Real>& row : vfsim::read_numeric_csv(in, name, {"x", "y", "z"}))
    vertices.push_back({row[0], row[1], row[2]});
  return vertices;
}

std::string check_task_size(std::size_t segment_count, std::size_t vertex_count) {
  constexpr std::size_t kMaxVertices = std::numeric_limits<decltype(vf::protocol::WireTaskHeader::vertex_count)>::max();
  static_assert(kMaxVertices <= std::numeric_limits<decltype(vf::protocol::TaskUpload::first_vertex)>::max(),
                "every chunk start of a full path fits first_vertex");
  if (segment_count < 1 || segment_count > vf::protocol::kMaxTaskSegments)
    return std::to_string(segment_count) + " segments; a task has 1.." +
           std::to_string(vf::protocol::kMaxTaskSegments);
  if (vertex_count > kMaxVertices)
    return std::to_string(vertex_count) + " path vertices; the wire carries at most " + std::to_string(kMaxVertices) +
           " (a 16-bit count), and the firmware's path buffer may hold fewer";
  return "";
}

}  // namespace vflink
