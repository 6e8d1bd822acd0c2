#pragma once
// A program vfsim runs beside itself (vftrack, QEMU, vf_firmware_host), in
// one place, so that no child ever outlives vfsim:
// - the child gets PR_SET_PDEATHSIG: it dies with vfsim, even of SIGKILL;
// - stop() (and the destructor) sends SIGTERM, then SIGKILL after a grace
//   time, and reaps it;
// - SIGINT and SIGTERM kill and reap every live child in the handler and
//   set interrupted(). The waits of a run turn that into
//   an error, so the run ends with its trace written and says why; a second
//   signal ends vfsim at once.
#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace vfsim::world {

// Descriptors for the child's stdin, stdout and stderr.
struct ChildStdio {
  static constexpr int kNull = -1;     // /dev/null
  static constexpr int kInherit = -2;  // vfsim's own
  int in = kNull;
  int out = kNull;
  int err = kNull;
};

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess() { stop(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Runs argv[0] (a path, or a name looked up in PATH). Throws
  // std::runtime_error when it cannot fork, or after an interrupt.
  void start(const std::vector<std::string>& argv, const ChildStdio& stdio);
  // SIGTERM, up to `grace_s` for it to exit, then SIGKILL; reaped either way.
  void stop(double grace_s = 2.0);
  // The child has exited (and is reaped).
  bool exited();
  bool running() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

// Installs the handler above now (ChildProcess::start does it too): a run
// with no child (a board on a tty) still ends through its waits on Ctrl-C.
void catch_interrupts();
// A SIGINT or SIGTERM arrived since catch_interrupts().
bool interrupted();

double seconds_since(std::chrono::steady_clock::time_point t0);
// Waits for `fd` to become readable within what is left of `timeout_s`;
// false on time-out, on an error of poll(), or after an interrupt.
bool wait_readable(int fd, std::chrono::steady_clock::time_point t0, double timeout_s);

}  // namespace vfsim::world
