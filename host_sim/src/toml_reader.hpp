#pragma once
// Strict reading of TOML configuration: every key is known, every value has
// the right type and range, and every error names the file, the line, the key
// and what is wrong.
#include "vf/parameters.hpp"
#include "vf/types.hpp"

#include <toml++/toml.h>

#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vfsim {

// A configuration mistake. what() is the complete, user-facing message.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class TomlReader {
 public:
  // Parses the file; throws ConfigError on a syntax error.
  explicit TomlReader(std::string path);

  const std::string& path() const { return path_; }
  const toml::table& root() const { return root_; }

  // `where` is how the table is named in messages, e.g. "[fixture]".
  const toml::table* table(const toml::table& parent, std::string_view key,
                           std::string_view where, bool required) const;
  void check_keys(const toml::table& t, std::string_view where,
                  std::initializer_list<std::string_view> allowed) const;

  // A finite number that fits single precision (|x| <= 3.4e38: the core
  // computes in float, so 1e39 or 1e300 is refused here, once for all keys).
  double number(const toml::table& t, std::string_view where, std::string_view key) const;
  // A parameter of the core: in the range of its row of the parameter table
  // (vf/parameters.hpp), as the core will see it (in float). `key` is how the
  // file spells it (a scenario says "v_max_m_per_s" for the table's v_max).
  double param(const toml::table& t, std::string_view where, std::string_view key, vf::ParamKey row) const;
  double param_or(const toml::table& t, std::string_view where, std::string_view key, vf::ParamKey row,
                  double fallback) const;
  std::int64_t integer_param(const toml::table& t, std::string_view where, std::string_view key,
                             vf::ParamKey row) const;
  vf::Vec3 vec3_param(const toml::table& t, std::string_view where, std::string_view key, vf::ParamKey row) const;
  double number_or(const toml::table& t, std::string_view where, std::string_view key,
                   double fallback) const;
  // A number that must lie in [lo, hi] (open at an end when that flag is set).
  double number_in(const toml::table& t, std::string_view where, std::string_view key, double lo,
                   double hi, bool lo_open = false, bool hi_open = false) const;
  std::int64_t integer(const toml::table& t, std::string_view where, std::string_view key) const;
  std::string string(const toml::table& t, std::string_view where, std::string_view key) const;
  bool boolean_or(const toml::table& t, std::string_view where, std::string_view key, bool fallback) const;
  bool has(const toml::table& t, std::string_view key) const { return t.contains(key); }
  vf::Vec3 vec3(const toml::table& t, std::string_view where, std::string_view key) const;
  // A list of 3-vectors (2-vectors get z = 0), at most `max_count` of them.
  std::vector<vf::Vec3> points(const toml::table& t, std::string_view where, std::string_view key,
                               std::size_t max_count) const;

  // Fails unless v fits single precision.
  void check_single(const toml::node* at, std::string_view where, std::string_view key, double v) const;
  [[noreturn]] void fail(const toml::node* at, std::string_view where, std::string_view key,
                         const std::string& message) const;

 private:
  std::string path_;
  toml::table root_;
};

}  // namespace vfsim
