#include "input.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace vftrack {
namespace {

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

}  // namespace

std::string parse_world_line(const std::string& line, WorldLine* out) {
  const std::string want = " (want TICK T_S X Y Z: a tick in [0, 2^32), then four finite numbers)";
  if (line.size() > kMaxWorldLine) return "a line longer than " + std::to_string(kMaxWorldLine) + " characters" + want;
  if (line.find('\0') != std::string::npos) return "a NUL byte in the line" + want;
  const char* p = line.c_str();
  while (blank(*p)) ++p;
  if (*p < '0' || *p > '9') return "the tick is not a decimal integer" + want;
  char* end = nullptr;
  errno = 0;
  const unsigned long long tick = std::strtoull(p, &end, 10);
  if (errno == ERANGE || tick > 0xFFFFFFFFULL) return "the tick is out of range" + want;
  WorldLine w;
  w.tick = static_cast<std::uint32_t>(tick);
  static const char* names[] = {"T_S", "X", "Y", "Z"};
  double* fields[] = {&w.t_s, &w.tip_m[0], &w.tip_m[1], &w.tip_m[2]};
  for (std::size_t i = 0; i < 4; ++i) {
    p = end;
    if (!blank(*p)) return std::string("no blank before ") + names[i] + want;
    while (blank(*p)) ++p;
    *fields[i] = std::strtod(p, &end);
    if (end == p) return std::string(names[i]) + " is not a number" + want;
    if (!std::isfinite(*fields[i])) return std::string(names[i]) + " is not finite" + want;
  }
  p = end;
  while (blank(*p)) ++p;
  if (*p != '\0') return "text after Z" + want;
  *out = w;
  return "";
}

bool read_line(std::FILE* in, std::string* line) {
  line->clear();
  int c = 0;
  bool any = false;
  while ((c = std::fgetc(in)) != EOF) {
    any = true;
    if (c == '\n') return true;
    if (line->size() <= kMaxWorldLine) line->push_back(static_cast<char>(c));
  }
  return any;
}

}  // namespace vftrack
