#pragma once
// The host tools' command line, in one place: a usage error (an unknown or
// missing option, a value that does not convert or fails its check) prints
// CLI11's message and exits 2, as docs say; --help prints the help and exits
// 0. CLI11 itself would exit with its own codes (105-114).
#include <CLI/CLI.hpp>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <exception>
#include <cstdlib>
#include <string>

namespace vf::cli {

constexpr int kUsageError = 2;

// The exit code for `e`, after CLI11 has printed it: 0 for --help, else 2.
inline int exit_code(const CLI::App& app, const CLI::ParseError& e) {
  return app.exit(e) == static_cast<int>(CLI::ExitCodes::Success) ? 0 : kUsageError;
}

// A number the program stores in single precision: finite and within
// +-FLT_MAX ("nan", "inf" and "1e39" are not).
inline bool fits_single_precision(double x) { return std::isfinite(x) && std::fabs(x) <= static_cast<double>(FLT_MAX); }

// The check of an option read into a float (or cast to one later).
inline CLI::Validator finite_real() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size()) return "not a number: '" + text + "'";
        if (!fits_single_precision(x))
          return "must be a finite number within single precision (|x| <= 3.4e38), got '" + text + "'";
        return {};
      },
      "FINITE");
}

// A tool's whole program, so that no exception leaves main: one is
// reported as "TOOL: what" and the process exits 1 (never std::terminate,
// which would abort without saying why).
template <class Program>
int run_reporting_errors(const char* tool, Program program) noexcept {
  try {
    return program();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: unknown exception\n", tool);
  }
  return 1;
}

}  // namespace vf::cli

// Use in main() in place of CLI11_PARSE.
#define VF_CLI_PARSE(app, argc, argv)                 \
  try {                                               \
    (app).parse((argc), (argv));                      \
  } catch (const CLI::ParseError& parse_error) {      \
    return ::vf::cli::exit_code((app), parse_error);  \
  }
