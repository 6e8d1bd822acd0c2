#pragma once
// The CSV streams of `vfsim law`: strict input (exact header, finite numbers),
// and output whose floats print with enough digits to round-trip.
#include "vf/types.hpp"

#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vfsim {

class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads a whole CSV with exactly the given header columns, every field a
// finite number. `name` is used in messages ("in.csv:7: ...").
std::vector<std::vector<vf::Real>> read_numeric_csv(std::istream& in, const std::string& name,
                                                    const std::vector<std::string>& header);

// A whole field (no spaces) as a float, with an optional leading '+'. False
// when it is not a number or overflows single precision; "nan" and "inf"
// are read (the caller decides about them).
bool parse_real(const std::string& field, vf::Real* value);

// Shortest text that reads back to the same float.
std::string format_real(vf::Real x);

}  // namespace vfsim
