#pragma once
// Hardware-in-the-loop (docs/hil.md): the world drives the real firmware
// over serial links instead of an in-process runtime. The firmware is the
// mps2_an386 HIL image under QEMU, the host board's vf_firmware_host --hil
// as a separate process, or a board on a tty. Its host link carries the same
// bytes as the in-process port (Start, tracker measurements; telemetry
// back), and its HIL link carries encoder counts and force codes in, PWM out.
#include "vfsim/world/child_process.hpp"
#include "vfsim/world/controller.hpp"
#include "vfsim/world/runtime_controller.hpp"
#include "vfsim/world/sha256.hpp"

#include "vf/protocol/frame.hpp"
#include "vf/protocol/messages.hpp"

#include <sys/types.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace vfsim::world {

struct HilOptions {
  std::string target = "qemu";  // "qemu", "host-process", or the tty of a board's HIL link
  std::string firmware;         // QEMU: the ELF; host-process: the executable. Empty: the build's own
  std::string host_link_tty;    // a board: the tty of its host link
  int baud = 921600;            // a board's ttys
  vf::protocol::HilMode mode = vf::protocol::HilMode::LockStep;
  double timeout_s = 2.0;       // the longest wait for any answer
  std::string log_path;         // the firmware's own output (QEMU's serial-less text, the process's stdout)
  std::string host_stream_path; // every byte of the firmware's host link (telemetry), raw; empty: none
  // Fault injection (tests, docs/hil.md): flip one byte of this tick's
  // HilSensing frame, so that its CRC fails and the firmware must drop it.
  std::int64_t corrupt_sensing_tick = -1;
};

// A firmware and its two links. Launches (and on destruction stops and
// reaps) QEMU or the host process; a board is only opened. Throws
// std::runtime_error naming what failed.
class HilTarget {
 public:
  explicit HilTarget(const HilOptions& opt);
  ~HilTarget();
  HilTarget(const HilTarget&) = delete;
  HilTarget& operator=(const HilTarget&) = delete;
  int host_fd() const { return host_fd_; }
  int hil_fd() const { return hil_fd_; }
  const std::string& description() const { return description_; }

 private:
  void spawn(const std::vector<std::string>& argv, const std::string& log_path, bool capture_stdout);
  void stop_child();
  int host_fd_ = -1;
  int hil_fd_ = -1;
  ChildProcess child_;
  int child_stdout_ = -1;
  std::string dir_;  // QEMU's sockets
  std::string description_;
};

class HilController final : public ControllerUnderTest {
 public:
  // Starts the target and configures the firmware with runtime_config(cfg)
  // and the path; throws std::invalid_argument when the firmware rejects
  // the configuration, std::runtime_error when the target fails.
  HilController(const ControllerSpec& cfg, double tick_hz, double tare_s, const HilOptions& opt);
  ~HilController() override;
  const ControllerState& step(const ControllerInput& in, double dt_s) override;
  std::string telemetry_sha256() override;
  bool brake() const override { return brake_; }
  std::uint32_t sensing_timeouts() const { return sensing_timeouts_; }
  std::uint32_t firmware_bad_frames() const { return firmware_bad_frames_; }

 private:
  template <class M>
  void send_hil(const M& m);
  void write_all(int fd, const std::uint8_t* data, std::size_t size, const char* what);
  bool read_frame(int fd, vf::protocol::FrameDecoder& d, std::vector<std::uint8_t>& pending, double timeout_s,
                  const char* what);
  void configure(const ControllerSpec& cfg, double tick_hz, double tare_s);
  void drain_host_link(std::uint32_t total, double timeout_s);
  void take_host_bytes(const std::uint8_t* data, std::size_t n);

  HilOptions opt_;
  std::unique_ptr<HilTarget> target_;
  HostLinkFeed feed_;
  vf::protocol::MessageEncoder hil_encoder_;
  vf::protocol::FrameDecoder hil_decoder_;
  vf::protocol::FrameDecoder host_decoder_;
  std::vector<std::uint8_t> hil_pending_;
  std::vector<std::uint8_t> host_bytes_;
  Sha256 tx_hash_;
  std::FILE* host_stream_ = nullptr;
  std::uint32_t host_rx_total_ = 0;
  std::uint32_t host_tx_total_ = 0;
  std::int64_t tick_ = 0;
  std::uint64_t firmware_time_offset_us_ = 0;
  bool brake_ = true;
  std::uint32_t sensing_timeouts_ = 0;
  std::uint32_t firmware_bad_frames_ = 0;
  ControllerState st_;
};


}  // namespace vfsim::world
