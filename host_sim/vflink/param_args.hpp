#pragma once
// `vflink param NAME=VALUE ...`: each assignment is checked against the
// parameter table (vf/parameters.hpp) before anything is sent.
#include "vf/protocol/messages.hpp"

#include <string>

namespace vflink {

// Parses one NAME=VALUE into a ParamSet entry. The name is a ParamSet row of
// the table; the value is the whole text after '=', a finite number that fits
// single precision, inside the row's range (for kappa and v_max a negative
// value stands for infinity, as on the wire). Returns "" or what is wrong.
std::string parse_param_assignment(const std::string& assignment, vf::protocol::ParamEntry* entry);

// The ParamSet names, comma separated.
std::string settable_param_names();

}  // namespace vflink
