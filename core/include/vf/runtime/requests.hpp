#pragma once
// What may be asked of the controller between ticks, in the domain's
// terms. The host link makes these from wire messages (vf/link/); tests
// and the simulator may make them directly.
#include "vf/parameters.hpp"

namespace vf::runtime {

enum class RunCommand : std::uint8_t { Start, Stop, Tare, ClearFault };

// One parameter change: a settable row of vf/parameters.hpp and its new
// value. A "no limit" row (kappa, v_max) takes +infinity; a value that
// arrived not computable is NaN, and is refused.
struct ParamChange {
  ParamKey key = ParamKey::C;
  Real value = 0;
};

// All or nothing: every change is checked before any is applied.
constexpr std::size_t kMaxParamChanges = 16;
struct ParamRequest {
  std::uint8_t count = 0;
  ParamChange changes[kMaxParamChanges];
};

}  // namespace vf::runtime
