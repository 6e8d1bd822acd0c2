#pragma once
// The answer of a configuration check: ok, or which field is wrong and where.
#include "vf/parameters.hpp"

namespace vf {

struct ConfigError {
  const char* field = nullptr;  // e.g. "sensing.axis.counts_per_m"; nullptr when ok
  const char* problem = nullptr;  // e.g. "must be finite and > 0"
  int index = -1;               // the axis, channel or segment, or -1

  bool ok() const { return field == nullptr; }
  static ConfigError none() { return {}; }
  static ConfigError at(const char* f, const char* p, int i = -1) { return {f, p, i}; }
};

// A value out of its range in the parameter table (vf/parameters.hpp): the
// table's name and problem.
inline ConfigError table_error(ParamKey key, int index = -1) {
  const ParamInfo& p = param_info(key);
  return ConfigError::at(p.name, p.problem, index);
}

// One value of a configuration and its row.
struct RowValue {
  ParamKey key;
  Real value;
};

// The first value out of its row's range, as table_error; none when every
// value is inside.
template <std::size_t N>
ConfigError check_rows(const RowValue (&values)[N]) {
  for (const RowValue& v : values) {
    if (!param_ok(v.key, v.value)) return table_error(v.key);
  }
  return ConfigError::none();
}

}  // namespace vf
