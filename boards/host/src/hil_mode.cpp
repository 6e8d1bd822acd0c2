#include "vf/board/host/hil_mode.hpp"

#include "vf/board/host/board.hpp"
#include "vf/hil/server.hpp"

#include <poll.h>

#include <cstdio>

namespace vf::board::host {
namespace {

// The host board's side of vf::hil::Platform: poll(2) for input, and stop
// on a signal or a hang-up of either link.
class HostPlatform final : public hil::Platform {
 public:
  HostPlatform(PosixSerialPort& host_link, PosixSerialPort& hil_link, const volatile std::sig_atomic_t& stop)
      : host_link_(host_link), hil_link_(hil_link), stop_(stop) {}
  bool should_stop() override { return stop_ != 0 || host_link_.closed() || hil_link_.closed(); }
  void wait_for_input(std::uint32_t timeout_us) override {
    pollfd fds[2] = {{host_link_.fd(), POLLIN, 0}, {hil_link_.fd(), POLLIN, 0}};
    const int ms = static_cast<int>((timeout_us + 999U) / 1000U);
    (void)::poll(fds, 2, ms);
  }

 private:
  PosixSerialPort& host_link_;
  PosixSerialPort& hil_link_;
  const volatile std::sig_atomic_t& stop_;
};

PosixSerialPort g_hil_link;

}  // namespace

int run_hil(Board& board, int hil_fd, const volatile std::sig_atomic_t& stop) {
  g_hil_link.attach(hil_fd);
  HostPlatform platform(board.host_link, g_hil_link, stop);
  static hil::Server server(
      hil::Board{board.host_link, g_hil_link, board.clock, board.watchdog, board.path, board.tracker, platform});
  server.run();
  std::printf("hil: sessions=%u ticks=%u sensing_timeouts=%u bad_frames=%u\n", server.sessions(), server.ticks(),
              server.sensing_timeouts(), server.bad_frames());
  g_hil_link.close();
  return 0;
}

}  // namespace vf::board::host
