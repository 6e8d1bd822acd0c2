#include "param_args.hpp"

#include "vf/parameters.hpp"

#include <cctype>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdlib>

namespace vflink {

std::string settable_param_names() {
  std::string names;
  for (std::size_t i = 0; i < vf::param_count(); ++i) {
    const vf::ParamInfo& p = vf::param_at(i);
    if (p.live == vf::Live::NotSettable) continue;
    names += (names.empty() ? "" : ", ") + std::string(p.name);
  }
  return names;
}

std::string parse_param_assignment(const std::string& assignment, vf::protocol::ParamEntry* entry) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) return "'" + assignment + "' is not NAME=VALUE";
  const std::string name = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  const vf::ParamInfo* p = vf::find_param(name.c_str());
  if (p == nullptr || p->live == vf::Live::NotSettable) {
    return "unknown parameter '" + name + "' (known: " + settable_param_names() + ")";
  }
  errno = 0;
  char* end = nullptr;
  const double v = text.empty() || std::isspace(static_cast<unsigned char>(text[0])) != 0
                       ? 0.0
                       : std::strtod(text.c_str(), &end);
  if (end == nullptr || end != text.c_str() + text.size()) {
    return "'" + assignment + "': '" + text + "' is not a number";
  }
  if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(FLT_MAX)) {
    return "'" + assignment + "': " + text + " is not a finite number that fits single precision";
  }
  const float value = static_cast<float>(v);
  const float as_applied = p->type == vf::ParamType::RealOrInfinity ? vf::protocol::limit_from_wire(value) : value;
  if (!vf::param_ok(*p, as_applied)) {
    return "'" + assignment + "': " + p->name + " " + p->problem +
           (p->type == vf::ParamType::RealOrInfinity ? " (a negative value: infinity)" : "");
  }
  entry->param = static_cast<std::uint8_t>(p->key);
  entry->value = value;
  return "";
}

}  // namespace vflink
