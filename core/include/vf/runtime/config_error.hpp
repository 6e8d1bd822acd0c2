#pragma once
// The answer of a configuration check: ok, or which field is wrong and where.
namespace vf::runtime {

struct ConfigError {
  const char* field = nullptr;  // e.g. "sensing.axis.counts_per_m"; nullptr when ok
  const char* problem = nullptr;  // e.g. "must be finite and > 0"
  int index = -1;               // the axis, channel or segment, or -1

  bool ok() const { return field == nullptr; }
  static ConfigError none() { return {}; }
  static ConfigError at(const char* f, const char* p, int i = -1) { return {f, p, i}; }
};

}  // namespace vf::runtime
