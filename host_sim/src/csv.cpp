#include "csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace vfsim {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  for (char ch : line) {
    if (ch == ',') {
      fields.push_back(field);
      field.clear();
    } else {
      field += ch;
    }
  }
  fields.push_back(field);
  return fields;
}

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

}  // namespace

std::vector<std::vector<vf::Real>> read_numeric_csv(std::istream& in, const std::string& name,
                                                    const std::vector<std::string>& header) {
  std::string expected;
  for (const std::string& h : header) expected += (expected.empty() ? "" : ",") + h;
  std::string line;
  if (!std::getline(in, line)) throw CsvError(name + ":1: empty input, expected the header \"" + expected + "\"");
  std::vector<std::string> got = split(line);
  for (std::string& g : got) g = trim(g);
  if (got != header)
    throw CsvError(name + ":1: wrong header \"" + trim(line) + "\", expected \"" + expected + "\"");

  std::vector<std::vector<vf::Real>> rows;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::vector<std::string> fields = split(line);
    const std::string at = name + ":" + std::to_string(line_no) + ": ";
    if (fields.size() != header.size())
      throw CsvError(at + "expected " + std::to_string(header.size()) + " fields, got " +
                     std::to_string(fields.size()));
    std::vector<vf::Real> row(header.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string f = trim(fields[i]);
      vf::Real value = 0;
      if (!parse_real(f, &value))
        throw CsvError(at + "field " + header[i] + ": \"" + f + "\" is not a number");
      if (!std::isfinite(value))
        throw CsvError(at + "field " + header[i] + ": \"" + f + "\" is not finite");
      row[i] = value;
    }
    rows.push_back(row);
  }
  return rows;
}

bool parse_real(const std::string& field, vf::Real* value) {
  const char* first = field.data();
  const char* last = field.data() + field.size();
  if (!field.empty() && *first == '+') {
    ++first;
    if (first != last && *first == '-') return false;  // "+-1"
  }
  const auto res = std::from_chars(first, last, *value);
  return !field.empty() && res.ec == std::errc() && res.ptr == last;
}

std::string format_real(vf::Real x) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

}  // namespace vfsim
