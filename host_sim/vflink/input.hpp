#pragma once
// vflink's input checks, in a library of their own so that vflink and its
// libFuzzer harness (tests/fuzz/fuzz_vflink_lines.cpp) run the same code:
// strict numbers for the command-line options, the path CSV and the counts
// a task must fit before it is cut into frames.
#include "vf/protocol/messages.hpp"

#include <array>
#include <cstddef>
#include <istream>
#include <string>
#include <vector>

namespace vflink {

// A whole option value as a finite float: "0.3abc", "", "nan", "inf" and
// values that overflow single precision ("1e39") are refused with a message
// that names `option`. Returns "" when `text` is good, with *value set.
std::string parse_finite_float(const std::string& option, const std::string& text, float* value);

// A whole option value as a decimal integer in [min, max] ("5abc", "1e3",
// "0x10" and out-of-range values are refused). "" when good, with *value set.
std::string parse_integer(const std::string& option, const std::string& text, long long min, long long max,
                          long long* value);

// The path CSV of `vflink upload --path`: the header "x,y,z", then one
// vertex a line, metres, every field a finite float (vfsim law's reader,
// host_sim/src/csv.hpp). Throws vfsim::CsvError naming `name`, the line and
// the column.
std::vector<std::array<float, 3>> read_path_csv(std::istream& in, const std::string& name);

// "" if a one-or-more-segment task with this many vertices fits the wire
// (16-bit vertex count and chunk start, at most kMaxTaskSegments segments),
// else what does not fit.
std::string check_task_size(std::size_t segment_count, std::size_t vertex_count);

}  // namespace vflink
