#pragma once
// The controller's answer to a request: done, or refused with a reason and a
// detail (which entry, segment or vertex). The host link sends a refusal as
// the Nack of the same number (vf/link/host_link.hpp).
#include <cstdint>

namespace vf::runtime {

enum class Refusal : std::uint8_t {
  Malformed = 1,        // inconsistent (count vs size, an enum value out of range)
  UnknownParam = 2,     // detail: index of the entry
  OutOfRange = 3,       // detail: index of the entry, or a MeasurementResult
  Busy = 4,             // not allowed in the current run state
  TaskInvalid = 5,      // detail: segment index, or vertex index
  NoTask = 6,           // start without a committed task
  Faulted = 7,          // a fault is latched; send ClearFault first
  UnknownCommand = 8,
  UnsupportedKind = 9,  // detail: segment index
  OutOfSequence = 10,   // a part that does not follow the previous one; detail: safety::Admission
  NotAccepted = 11,     // a valid request this node does not take
  FieldInvalid = 12,    // detail: vf::field_detail(segment, vf::ParamKey)
};

struct Reply {
  bool ok = true;
  Refusal reason = Refusal::Malformed;
  std::uint16_t detail = 0;
  static Reply ack() { return {}; }
  static Reply nack(Refusal r, std::uint16_t d = 0) { return {false, r, d}; }
};

}  // namespace vf::runtime
