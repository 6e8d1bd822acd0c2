#pragma once
// Strict checks of vflink's and vftrack's numeric options: CLI11 alone
// reads "nan", "1e39" and out-of-range integers. A failed check is a usage
// error, which VF_CLI_PARSE (vf/cli_parse.hpp) turns into exit 2.
#include "input.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <string>

namespace vflink {

// A CLI11 check that admits only a decimal integer in [min, max]
// (vflink::parse_integer), so CLI11's own conversion then reads it exactly.
inline CLI::Validator integer_in(long long min, long long max) {
  return CLI::Validator(
      [min, max](std::string& text) {
        long long v = 0;
        return parse_integer("value", text, min, max, &v);
      },
      "INT in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
}

// A CLI11 check that admits only a decimal integer in [0, 2^64).
inline CLI::Validator unsigned_64() {
  return CLI::Validator(
      [](std::string& text) {
        unsigned long long v = 0;
        const auto res = std::from_chars(text.data(), text.data() + text.size(), v);
        if (text.empty() || res.ec != std::errc() || res.ptr != text.data() + text.size())
          return "'" + text + "' is not a decimal integer in [0, 2^64)";
        return std::string();
      },
      "UINT64");
}

// A CLI11 check that admits only a whole finite number in [min, max], so
// "nan", "inf", "1e400" and "0.5abc" are usage errors.
inline CLI::Validator number_in(double min, double max) {
  return CLI::Validator(
      [min, max](std::string& text) {
        double v = 0;
        const auto res = std::from_chars(text.data(), text.data() + text.size(), v);
        if (text.empty() || res.ec != std::errc() || res.ptr != text.data() + text.size() || !std::isfinite(v))
          return "'" + text + "' is not a finite number";
        if (v < min || v > max) return "'" + text + "' is outside [" + std::to_string(min) + ", " + std::to_string(max) + "]";
        return std::string();
      },
      "NUMBER in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
}

}  // namespace vflink
