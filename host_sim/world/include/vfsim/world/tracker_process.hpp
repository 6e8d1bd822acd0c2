#pragma once
// `vfsim run --tracker process` (docs/vftrack.md, "vfsim run --tracker
// process"): the tracker is vftrack, a separate process, and its
// measurements reach the firmware over a real serial link (a pty) byte for
// byte.
//
// vftrack is started as `vftrack pty --scenario FILE --lock-step
// --world-stdin --seed N --quiet`; it prints `link: /dev/pts/N`, and the
// runner opens that slave in raw mode. On each tick where the world's camera
// captures or delivers a frame the runner asks vftrack (lock-step): a line
// "TICK T_S TIP_X TIP_Y TIP_Z" on vftrack's stdin (the camera's time and the
// true tool tip, as hex floats, so the doubles arrive exactly), then a
// Telemetry on the pty with the controller's sensed position (the tracker
// places the measured offset with it). vftrack answers with one frame: a
// TrackerMeasurement, whose wire bytes go to the firmware's link unchanged,
// or an Ack of the Telemetry ("nothing this time").
//
// The child never outlives the runner: the destructor kills (SIGKILL) and
// reaps it on every way out, exceptions included; SIGINT and SIGTERM kill
// and reap every live child before vfsim dies of the signal; and the child
// has PR_SET_PDEATHSIG, for a runner killed outright.
#include "vfsim/world/camera.hpp"
#include "vfsim/world/child_process.hpp"

#include "vf/protocol/frame.hpp"
#include "vf/protocol/messages.hpp"

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vfsim::world {

struct Scenario;

struct TrackerProcessOptions {
  std::string vftrack;        // the executable
  std::string scenario_file;  // its --scenario: the path and the camera
  std::uint64_t seed = 1;     // its --seed: the run's camera seed
  double timeout_s = 5.0;     // the longest wait for the link line or an answer
};

// The vftrack executable next to `exe` (the running vfsim): in its directory,
// or in vftrack/ below it (the build tree's layout). Empty when there is none.
std::string find_vftrack_next_to(const std::string& exe);
// The same for the running executable (/proc/self/exe).
std::string find_vftrack();

// Why a scenario cannot run with the process tracker and give the in-process
// tracker's results (empty: it can): vftrack reads the path, camera and seed
// from the scenario file, so a study may not sweep them.
std::string tracker_process_problem(const Scenario& s);

class TrackerProcess {
 public:
  // Starts vftrack and opens its link. Throws std::runtime_error naming
  // vftrack and what failed (no executable, no link line in time, ...).
  explicit TrackerProcess(const TrackerProcessOptions& opt);
  ~TrackerProcess();
  TrackerProcess(const TrackerProcess&) = delete;
  TrackerProcess& operator=(const TrackerProcess&) = delete;

  // One lock-step exchange for world tick `tick` at time t_s: returns the
  // wire bytes of the TrackerMeasurement vftrack answered with (delimiter
  // included), or nothing for its Ack. Throws std::runtime_error when
  // vftrack does not answer in time, answers otherwise, or is gone.
  const std::vector<std::uint8_t>& exchange(std::uint32_t tick, double t_s, const Vec3d& tip_m,
                                            const Vec3d& sensed_m);
  std::uint64_t exchanges() const { return exchanges_; }

 private:
  [[noreturn]] void fail(const std::string& what);
  void write_all(int fd, const std::string& what, const std::uint8_t* data, std::size_t size);
  void stop();

  TrackerProcessOptions opt_;
  ChildProcess child_;
  int stdin_fd_ = -1;   // the world lines
  int stdout_fd_ = -1;  // the link line
  int link_fd_ = -1;    // the pty slave
  vf::protocol::MessageEncoder encoder_;
  vf::protocol::FrameDecoder decoder_;
  std::vector<std::uint8_t> frame_bytes_;  // the answer being read, as it came
  std::vector<std::uint8_t> answer_;
  std::uint64_t exchanges_ = 0;
};

}  // namespace vfsim::world
