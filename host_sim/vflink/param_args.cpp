#include "param_args.hpp"

#include "input.hpp"
#include "vf/parameters.hpp"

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
  float value = 0;
  if (const std::string e = parse_finite_float("'" + assignment + "':", text, &value); !e.empty()) return e;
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
