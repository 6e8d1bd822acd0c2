#pragma once
// `vfsim law FIXTURE.toml < in.csv > out.csv`: one output row per input tick.
#include <iosfwd>
#include <string>

namespace vfsim {

// Returns the process exit code. On bad input it writes one clear message to
// `err` and nothing to `out`.
int run_law(const std::string& fixture_path, std::istream& in, const std::string& in_name,
            std::ostream& out, std::ostream& err);

}  // namespace vfsim
