#pragma once
// vf_firmware_host --hil LINK: the same runtime, with its encoders, force ADC
// and motors on a second link to a simulated world (vf::hil::Server,
// docs/hil.md) instead of the built-in stage.
#include <csignal>

namespace vf::board::host {

struct Board;

// Serves HIL sessions on `hil_fd` (the host link is the board's, attached
// already) until `stop` is set or a link hangs up.
int run_hil(Board& board, int hil_fd, const volatile std::sig_atomic_t& stop);

}  // namespace vf::board::host
