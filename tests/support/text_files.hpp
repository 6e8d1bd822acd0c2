#pragma once
// Reading what a command wrote, for the tests of host tools.
#include <fstream>
#include <initializer_list>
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

// Whether `parts` occur in `s` in this order, each after the one before
// (std::regex trips GCC 12's -Wmaybe-uninitialized at -O1).
inline bool contains_in_order(const std::string& s, std::initializer_list<std::string> parts) {
  std::size_t at = 0;
  for (const std::string& p : parts) {
    at = s.find(p, at);
    if (at == std::string::npos) return false;
    at += p.size();
  }
  return true;
}

}  // namespace vf::test
