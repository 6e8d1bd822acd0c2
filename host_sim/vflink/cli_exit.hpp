#pragma once
// The command-line parse of vflink and vftrack: integer options checked
// strictly, and the exit codes their
// docs give: 0 after --help or --version, 2 for any usage error (CLI11's own
// codes, 105-114, are not used).
#include "input.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <string>

namespace vflink {

// -1 when the command line parsed and the tool goes on; else the exit code,
// after CLI11 has printed the help or the error.
inline int parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return -1;
}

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
