// vf_firmware_host: the firmware's runtime as a Linux process. The host link
// is a pty, a socket or a tty; the robot is the built-in eq. (16) stage, or,
// with --hil LINK, a simulated world at the other end of a second link
// (docs/hil.md: `vfsim hil --target host-process` starts it so).
// A pty outlives its peers; a listening socket waits for the next host after
// a hang-up; any other link ends the run when the peer goes away.
//   vf_firmware_host --link pty            (prints the pty to open)
//   vflink monitor /dev/pts/N
#include "vf/board/host/board.hpp"
#include "vf/board/host/hil_mode.hpp"
#include "vf/board/host/link_device.hpp"
#include "vf/link/runtime.hpp"

#include <vf/cli_parse.hpp>

#include <csignal>
#include <cstdio>
#include <ctime>
#include <exception>

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// The whole program; main() catches what it throws (CLI11, the link
// setup and std::string may throw).
int run(int argc, char** argv) {
  namespace hb = vf::board::host;
  CLI::App app{"vfcore runtime on the host board: eq. (16) stage, host link on a pty/socket/tty"};
  std::string link_spec = "pty";
  int baud = 115200;
  float rate_hz = hb::kControlRateHz;
  double duration_s = 0;
  std::vector<float> hand_force{0, 0, 0};
  app.add_option("--link", link_spec, "pty, /dev/tty..., unix:PATH, unix-listen:PATH, tcp:HOST:PORT, tcp-listen:PORT")
      ->capture_default_str();
  app.add_option("--baud", baud, "baud rate of a tty")->capture_default_str();
  app.add_option("--rate", rate_hz, "control rate, Hz (100..10000)")->capture_default_str();
  app.add_option("--duration", duration_s, "stop after this many seconds (0: until Ctrl-C or hang-up)");
  app.add_option("--hand-force", hand_force,
                 "hand force on the handle while running, N (fx fy fz); off during the tare")
      ->expected(3);
  std::string hil_spec;
  app.add_option("--hil", hil_spec,
                 "HIL link (same forms as --link): encoders, force and motors are a simulated world's, "
                 "configured and ticked over it (docs/hil.md)");
  VF_CLI_PARSE(app, argc, argv)

  hb::OpenedLink link = hb::open_link(link_spec, baud);
  if (link.fd < 0) {
    std::fprintf(stderr, "vf_firmware_host: %s\n", link.error.c_str());
    return 2;
  }
  if (!link.peer.empty()) std::printf("link: %s\n", link.peer.c_str());
  std::fflush(stdout);
  hb::Board& board = hb::initialize();
  board.host_link.attach(link.fd);
  link.fd = -1;  // the port owns it now
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  if (!hil_spec.empty()) {
    hb::OpenedLink hil = hb::open_link(hil_spec, baud);
    if (hil.fd < 0) {
      std::fprintf(stderr, "vf_firmware_host: --hil: %s\n", hil.error.c_str());
      return 2;
    }
    if (!hil.peer.empty()) std::printf("hil: %s\n", hil.peer.c_str());
    std::fflush(stdout);
    const int fd = hil.fd;
    hil.fd = -1;  // the HIL port owns it
    const int rc = hb::run_hil(board, fd, g_stop);
    hb::close_link(hil);
    hb::close_link(link);
    return rc;
  }

  vf::runtime::Runtime runtime(board.devices(), board.path, board.tracker);
  const vf::ConfigError e = runtime.configure(hb::default_config(rate_hz));
  if (!e.ok()) {
    std::fprintf(stderr, "vf_firmware_host: configuration: %s %s (index %d)\n", e.field, e.problem, e.index);
    return 2;
  }
  const double period_s = 1.0 / static_cast<double>(rate_hz);

  const long period_ns = static_cast<long>(1e9 / static_cast<double>(rate_hz));
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const std::uint64_t ticks = duration_s > 0 ? static_cast<std::uint64_t>(duration_s * static_cast<double>(rate_hz)) : 0;
  for (std::uint64_t k = 0; g_stop == 0 && (ticks == 0 || k < ticks); ++k) {
    runtime.tick();
    // The operator's hand is off the handle until the tare is done.
    const bool running = runtime.controller().state().run_state == vf::runtime::RunState::Running;
    board.stage.set_hand_force_n(running ? static_cast<double>(hand_force[0]) : 0.0,
                                 running ? static_cast<double>(hand_force[1]) : 0.0,
                                 running ? static_cast<double>(hand_force[2]) : 0.0);
    board.stage.advance(period_s);
    if (board.host_link.closed()) {
      // A listening socket serves one host at a time: wait for the next one
      // (the simulated world waits too). Any other link ends the run.
      const bool listening = link_spec.find("-listen:") != std::string::npos;
      if (!listening) break;
      hb::OpenedLink again = hb::open_link(link_spec, baud);
      if (again.fd < 0) {
        std::fprintf(stderr, "vf_firmware_host: %s\n", again.error.c_str());
        break;
      }
      board.host_link.attach(again.fd);
      clock_gettime(CLOCK_MONOTONIC, &next);
    }
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  const auto& s = runtime.controller().state();
  const vf::safety::DeviceDetector& timing = runtime.controller().device_detector();
  std::printf("ticks=%u late_ticks=%u worst_interval_ms=%.3f frames_dropped=%u state=%s\n", s.tick,
              timing.late_ticks(), static_cast<double>(timing.worst_interval_s()) * 1e3,
              runtime.link().decoder_counters().dropped(), vf::runtime::run_state_name(s.run_state));
  hb::close_link(link);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return vf::cli::run_reporting_errors("vf_firmware_host", [&] { return run(argc, argv); });
}
