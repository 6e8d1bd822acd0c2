#pragma once
// The firmware's side of a HIL session (docs/hil.md). The world configures
// the firmware over the HIL link -- the controller's configuration image
// (HilConfigImage), the path (HilPath), then HilStart -- and the firmware
// answers HilReady. Then it ticks:
// - lock-step: one tick per HilSensing, on the world's clock, with the host
//   link gated to the bytes the world sent before that tick. A run is then a
//   pure function of the world's bytes: the same telemetry, bit for bit, as
//   the simulator's in-process runtime.
// - free-running: its own clock ticks; the latest HilSensing is used, and
//   one older than the timeout makes the tick a sensor timeout (a fault).
// Every tick ends with a HilActuation. A HilSensing that does not come in
// time (lost, or dropped for a bad CRC) runs the tick on a timeout status:
// the supervisor latches the encoder and force timeouts, the motors are
// disabled and braked, and the bad frame is counted.
// The next HilConfigImage or HilPath ends the session and starts the next.
#include "vf/closest_point.hpp"
#include "vf/hil/devices.hpp"
#include "vf/protocol/frame.hpp"
#include "vf/link/config_image.hpp"
#include "vf/link/runtime.hpp"

namespace vf::hil {

struct Board {
  hal::SerialPort& host_link;
  hal::SerialPort& hil_link;
  hal::Clock& clock;  // the board's own clock: timeouts, free-running ticks
  hal::Watchdog& watchdog;
  Path& path;
  ClosestPointTracker& tracker;
  Platform& platform;
};

class Server {
 public:
  explicit Server(const Board& board);
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Serves sessions until the platform says stop.
  void run();

  // For a board's report at exit.
  std::uint32_t sessions() const { return sessions_; }
  std::uint32_t ticks() const { return ticks_; }
  std::uint32_t sensing_timeouts() const { return sensing_timeouts_; }
  std::uint32_t bad_frames() const;

 private:
  enum class Next : std::uint8_t { Frame, Timeout, Stop, Setup };
  Next next_frame(std::uint64_t deadline_us);
  // The next valid HilSensing (Frame), or Setup when a setup frame ends the
  // session (it is handled next), or Timeout or Stop.
  Next next_sensing(std::uint64_t deadline_us, protocol::HilSensing& m);
  bool is_setup_frame() const;
  void take_setup_frame();
  void start_session();
  void run_lock_step();
  void run_free_running();
  void tick_and_answer(std::uint32_t tick, bool timed_out);
  void answer_ready(protocol::HilResult result, std::uint16_t detail, const char* a, const char* b);
  template <class M>
  void send(const M& m);
  runtime::Runtime& runtime() { return *reinterpret_cast<runtime::Runtime*>(runtime_storage_); }
  void destroy_runtime();

  Board board_;
  protocol::FrameDecoder decoder_;
  protocol::MessageEncoder encoder_;
  std::uint8_t rx_[64] = {};
  std::size_t rx_size_ = 0;
  std::size_t rx_pos_ = 0;
  std::uint32_t malformed_ = 0;  // valid frames whose payload does not decode

  // The session being set up.
  std::uint8_t image_[runtime::kMaxConfigImage] = {};
  std::size_t image_size_ = 0;
  bool image_bad_ = false;
  std::uint16_t vertex_count_ = 0;
  std::uint16_t vertex_crc_ = protocol::kCrcInit;
  bool path_bad_ = false;
  std::uint16_t path_bad_index_ = 0;
  protocol::HilStart start_;
  runtime::ControllerConfig config_;
  bool pending_setup_ = false;  // a setup frame ended the last session: handle it first

  // The session running.
  SensingInput sensing_;
  board::sim::MemoryMotorPwm motors_;
  board::sim::SimClock world_clock_;
  GatedSerialPort gate_;
  alignas(runtime::Runtime) unsigned char runtime_storage_[sizeof(runtime::Runtime)] = {};
  bool runtime_live_ = false;
  std::uint32_t sessions_ = 0;
  std::uint32_t ticks_ = 0;
  std::uint32_t sensing_timeouts_ = 0;
};

}  // namespace vf::hil
