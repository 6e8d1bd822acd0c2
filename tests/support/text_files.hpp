#pragma once
// Reading what a command wrote, for the tests of host tools.
#include <fstream>
#include <sstream>
#include <string>

namespace vf::test {

inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace vf::test
