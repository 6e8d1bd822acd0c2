#include "vf/board/host/posix_serial_port.hpp"

#include <cerrno>
#include <fcntl.h>
#include <unistd.h>

namespace vf::board::host {

void PosixSerialPort::attach(int fd) {
  close();
  fd_ = fd;
  closed_ = false;
  const int flags = fcntl(fd, F_GETFL, 0);
  if (flags < 0 || fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) closed_ = true;
}

void PosixSerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::size_t PosixSerialPort::read(std::uint8_t* data, std::size_t capacity) {
  if (fd_ < 0 || closed_ || capacity == 0) return 0;
  const ssize_t n = ::read(fd_, data, capacity);
  if (n > 0) return static_cast<std::size_t>(n);
  if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) closed_ = true;
  return 0;
}

std::size_t PosixSerialPort::write(const std::uint8_t* data, std::size_t size) {
  if (fd_ < 0 || closed_ || size == 0) return 0;
  const ssize_t n = ::write(fd_, data, size);
  if (n > 0) return static_cast<std::size_t>(n);
  if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) closed_ = true;
  return 0;
}

}  // namespace vf::board::host
