#include "vf/board/host/link_device.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

namespace vf::board::host {
namespace {

std::string errno_text(const std::string& what) { return what + ": " + std::strerror(errno); }

bool set_nonblocking(int fd) {
  const int flags = fcntl(fd, F_GETFL, 0);
  return flags >= 0 && fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

bool baud_constant(int baud, speed_t* out) {
  switch (baud) {
    case 9600: *out = B9600; return true;
    case 19200: *out = B19200; return true;
    case 38400: *out = B38400; return true;
    case 57600: *out = B57600; return true;
    case 115200: *out = B115200; return true;
    case 230400: *out = B230400; return true;
    case 460800: *out = B460800; return true;
    case 921600: *out = B921600; return true;
    case 1000000: *out = B1000000; return true;
    case 2000000: *out = B2000000; return true;
    case 3000000: *out = B3000000; return true;
    default: return false;
  }
}

OpenedLink fail(const std::string& error, int fd = -1) {
  if (fd >= 0) ::close(fd);
  OpenedLink l;
  l.error = error;
  return l;
}

OpenedLink ready(int fd, const std::string& spec) {
  if (!set_nonblocking(fd)) return fail(errno_text(spec + ": cannot make non-blocking"), fd);
  OpenedLink l;
  l.fd = fd;
  return l;
}

OpenedLink open_tty(const std::string& path, int baud) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return fail(errno_text(path));
  const std::string e = make_raw_tty(fd, baud);
  if (!e.empty()) return fail(path + ": " + e, fd);
  return ready(fd, path);
}

OpenedLink open_unix(const std::string& path, bool listen_first) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) return fail("unix:" + path + ": path too long");
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd < 0) return fail(errno_text("unix socket"));
  const auto* sa = reinterpret_cast<const sockaddr*>(&addr);
  if (!listen_first) {
    if (connect(fd, sa, sizeof addr) != 0) return fail(errno_text("unix:" + path), fd);
    return ready(fd, "unix:" + path);
  }
  ::unlink(path.c_str());
  if (bind(fd, sa, sizeof addr) != 0 || listen(fd, 1) != 0) return fail(errno_text("unix-listen:" + path), fd);
  const int conn = accept(fd, nullptr, nullptr);
  ::close(fd);
  if (conn < 0) return fail(errno_text("unix-listen:" + path + ": accept"));
  return ready(conn, "unix-listen:" + path);
}

OpenedLink open_tcp(const std::string& host, const std::string& port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const int rc = getaddrinfo(host.c_str(), port.c_str(), &hints, &res);
  if (rc != 0) return fail("tcp:" + host + ":" + port + ": " + gai_strerror(rc));
  int fd = -1;
  for (addrinfo* a = res; a != nullptr; a = a->ai_next) {
    fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    if (connect(fd, a->ai_addr, a->ai_addrlen) == 0) break;
    ::close(fd);
    fd = -1;
  }
  freeaddrinfo(res);
  if (fd < 0) return fail(errno_text("tcp:" + host + ":" + port));
  const int one = 1;
  (void)setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return ready(fd, "tcp:" + host + ":" + port);
}

OpenedLink open_tcp_listen(const std::string& port) {
  const int fd = socket(AF_INET6, SOCK_STREAM, 0);
  if (fd < 0) return fail(errno_text("tcp-listen socket"));
  const int one = 1;
  (void)setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in6 addr{};
  addr.sin6_family = AF_INET6;
  addr.sin6_addr = in6addr_any;
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (end == port.c_str() || *end != '\0' || p < 1 || p > 65535) return fail("tcp-listen:" + port + ": not a port number", fd);
  addr.sin6_port = htons(static_cast<std::uint16_t>(p));
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 || listen(fd, 1) != 0) {
    return fail(errno_text("tcp-listen:" + port), fd);
  }
  const int conn = accept(fd, nullptr, nullptr);
  ::close(fd);
  if (conn < 0) return fail(errno_text("tcp-listen:" + port + ": accept"));
  (void)setsockopt(conn, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return ready(conn, "tcp-listen:" + port);
}

OpenedLink open_pty() {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0) return fail(errno_text("pty: posix_openpt"));
  if (grantpt(master) != 0 || unlockpt(master) != 0) return fail(errno_text("pty: grantpt/unlockpt"), master);
  const char* name = ptsname(master);
  if (name == nullptr) return fail(errno_text("pty: ptsname"), master);
  OpenedLink l = ready(master, "pty");
  if (l.fd < 0) return l;
  l.peer = name;
  // Hold the slave open in raw mode: no echo of our own output back to us
  // before the peer opens it, and no hang-up when the peer closes it.
  l.keep_open = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (l.keep_open >= 0) (void)make_raw_tty(l.keep_open, 115200);
  return l;
}

}  // namespace

std::string make_raw_tty(int fd, int baud) {
  speed_t speed = B115200;
  if (!baud_constant(baud, &speed)) return "unsupported baud rate " + std::to_string(baud);
  termios t{};
  if (tcgetattr(fd, &t) != 0) return errno_text("not a tty (tcgetattr)");
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (cfsetispeed(&t, speed) != 0 || cfsetospeed(&t, speed) != 0) return errno_text("cfsetspeed");
  if (tcsetattr(fd, TCSANOW, &t) != 0) return errno_text("tcsetattr");
  (void)tcflush(fd, TCIOFLUSH);
  return {};
}

OpenedLink open_link(const std::string& spec, int baud) {
  if (spec == "pty") return open_pty();
  if (spec.rfind("unix:", 0) == 0) return open_unix(spec.substr(5), false);
  if (spec.rfind("unix-listen:", 0) == 0) return open_unix(spec.substr(12), true);
  if (spec.rfind("tcp-listen:", 0) == 0) return open_tcp_listen(spec.substr(11));
  if (spec.rfind("tcp:", 0) == 0) {
    const std::string rest = spec.substr(4);
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string::npos) return fail(spec + ": expected tcp:HOST:PORT");
    return open_tcp(rest.substr(0, colon), rest.substr(colon + 1));
  }
  if (spec.rfind("/", 0) == 0) return open_tty(spec, baud);
  return fail("'" + spec + "': not a link (use /dev/..., unix:PATH, unix-listen:PATH, tcp:HOST:PORT, "
              "tcp-listen:PORT or pty)");
}

void close_link(OpenedLink& link) {
  if (link.fd >= 0) ::close(link.fd);
  if (link.keep_open >= 0) ::close(link.keep_open);
  link.fd = link.keep_open = -1;
}

}  // namespace vf::board::host
