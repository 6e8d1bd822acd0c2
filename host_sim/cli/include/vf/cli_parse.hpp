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

// A whole number of at least `min`, with a message a person reads ("must
// be a whole number of at least 1, got '0'") instead of CLI11's range of
// 0 to DBL_MAX printed in full.
inline CLI::Validator at_least(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        char* end = nullptr;
        const long long x = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || end != text.c_str() + text.size() || x < min)
          return "must be a whole number of at least " + std::to_string(min) + ", got '" + text + "'";
        return {};
      },
      ">=" + std::to_string(min));
}

// A real number in [lo, hi], printed as a person writes it ("0.001 to 86400 s").
inline CLI::Validator real_in(double lo, double hi, const std::string& unit) {
  char range[96];
  std::snprintf(range, sizeof range, "%g to %g%s%s", lo, hi, unit.empty() ? "" : " ", unit.c_str());
  const std::string text_range = range;
  return CLI::Validator(
      [lo, hi, text_range](std::string& text) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !(x >= lo && x <= hi))
          return "must be within " + text_range + ", got '" + text + "'";
        return {};
      },
      "[" + text_range + "]");
}

// The conventions of every tool's command line: --help shows each option's
// default (from the variable it is read into).
inline void conventions(CLI::App& app) { app.option_defaults()->always_capture_default(); }

// After a parse error: a missing or unknown subcommand gets the list of
// the valid ones, with what each does.
inline int parse_error_exit(CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  const auto subs = app.get_subcommands([](CLI::App*) { return true; });
  bool any_parsed = false;
  for (const CLI::App* sub : subs) any_parsed = any_parsed || sub->parsed();
  const bool subcommand_error = !subs.empty() && !any_parsed &&
                                (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr ||
                                 dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr);
  if (!subcommand_error) return exit_code(app, e);
  std::string given;
  for (int i = 1; i < argc && given.empty(); ++i)
    if (argv[i][0] != '-') given = argv[i];
  // An unknown option before any subcommand is CLI11's own message.
  if (given.empty() && dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) return exit_code(app, e);
  std::string tool = app.get_name();
  tool = tool.substr(tool.find_last_of('/') + 1);
  std::fprintf(stderr, "%s: %s; the subcommands are:\n", tool.c_str(),
               given.empty() ? "a subcommand is required" : ("unknown subcommand '" + given + "'").c_str());
  for (const CLI::App* sub : subs)
    std::fprintf(stderr, "  %-10s %s\n", sub->get_name().c_str(), sub->get_description().c_str());
  std::fprintf(stderr, "Run with --help for more information.\n");
  return kUsageError;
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
#define VF_CLI_PARSE(app, argc, argv)                                         \
  try {                                                                       \
    (app).parse((argc), (argv));                                              \
  } catch (const CLI::ParseError& parse_error) {                              \
    return ::vf::cli::parse_error_exit((app), parse_error, (argc), (argv));   \
  }
