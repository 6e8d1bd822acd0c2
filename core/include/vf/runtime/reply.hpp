#pragma once
// The answer to a host request: Ack, or Nack with a reason and detail.
#include "vf/protocol/messages.hpp"

namespace vf::runtime {

struct Reply {
  bool ok = true;
  protocol::NackReason reason = protocol::NackReason::Malformed;
  std::uint16_t detail = 0;

  static Reply ack() { return {}; }
  static Reply nack(protocol::NackReason r, std::uint16_t d = 0) { return {false, r, d}; }
};

}  // namespace vf::runtime
