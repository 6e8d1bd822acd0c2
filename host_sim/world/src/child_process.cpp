#include "vfsim/world/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace vfsim::world {
namespace {

// Every live child, for the handler (kill and waitpid are async-signal-safe).
constexpr std::size_t kMaxChildren = 64;
std::atomic<pid_t> g_children[kMaxChildren];
std::atomic<bool> g_interrupted{false};

void on_signal(int sig) {
  g_interrupted = true;  // first: a run that sees its child die must know why
  for (auto& slot : g_children) {
    const pid_t pid = slot.exchange(0);
    if (pid > 0) {
      (void)kill(pid, SIGKILL);
      (void)waitpid(pid, nullptr, 0);
    }
  }
  (void)signal(sig, SIG_DFL);  // the next one ends vfsim
}

}  // namespace

void catch_interrupts() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    (void)sigaction(SIGINT, &sa, nullptr);
    (void)sigaction(SIGTERM, &sa, nullptr);
    // A child gone mid-write must be an error of the write, not a SIGPIPE.
    (void)signal(SIGPIPE, SIG_IGN);
  });
}

namespace {

bool register_child(pid_t pid) {
  for (auto& slot : g_children) {
    pid_t free = 0;
    if (slot.compare_exchange_strong(free, pid)) return true;
  }
  return false;
}

// True when the caller owns the reaping (the handler did not take it).
bool unregister_child(pid_t pid) {
  for (auto& slot : g_children) {
    pid_t mine = pid;
    if (slot.compare_exchange_strong(mine, 0)) return true;
  }
  return false;
}

}  // namespace

bool interrupted() { return g_interrupted; }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool wait_readable(int fd, std::chrono::steady_clock::time_point t0, double timeout_s) {
  for (;;) {
    if (g_interrupted) return false;
    const double left_s = timeout_s - seconds_since(t0);
    if (left_s <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    // At most 100 ms at a time, so that an interrupt is seen soon.
    const int r = poll(&p, 1, static_cast<int>(std::ceil(std::min(left_s, 0.1) * 1000.0)));
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

void ChildProcess::start(const std::vector<std::string>& argv, const ChildStdio& stdio) {
  stop();
  catch_interrupts();
  if (g_interrupted) throw std::runtime_error("interrupted");
  // Everything the child needs is made before fork: after it, only
  // async-signal-safe calls until exec (other threads may hold locks).
  std::vector<std::string> args = argv;
  std::vector<char*> c_args;
  for (std::string& a : args) c_args.push_back(a.data());
  c_args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    (void)prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // vfsim died before the line above
    const int null_fd = open("/dev/null", O_RDWR);
    const int fds[3] = {stdio.in, stdio.out, stdio.err};
    for (int i = 0; i < 3; ++i) {
      if (fds[i] == ChildStdio::kInherit) continue;
      const int fd = fds[i] >= 0 ? fds[i] : null_fd;
      if (fd >= 0 && dup2(fd, i) < 0) _exit(127);
    }
    execvp(c_args[0], c_args.data());
    _exit(127);
  }
  pid_ = pid;
  if (!register_child(pid)) {
    stop(0);
    throw std::runtime_error("too many child processes at once");
  }
}

bool ChildProcess::exited() {
  if (pid_ <= 0) return true;
  int status = 0;
  // 0: still running; the pid: exited now; -1: already reaped by the handler.
  if (waitpid(pid_, &status, WNOHANG) == 0) return false;
  (void)unregister_child(pid_);
  pid_ = -1;
  return true;
}

void ChildProcess::stop(double grace_s) {
  if (pid_ <= 0) return;
  if (unregister_child(pid_)) {
    (void)kill(pid_, grace_s > 0 ? SIGTERM : SIGKILL);
    const auto t0 = std::chrono::steady_clock::now();
    int status = 0;
    for (;;) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_ || (r < 0 && errno != EINTR)) break;
      if (seconds_since(t0) > grace_s) {
        (void)kill(pid_, SIGKILL);
        while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
        }
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  pid_ = -1;
}

}  // namespace vfsim::world
