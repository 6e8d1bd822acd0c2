#pragma once
// vf::hal::SerialPort over a non-blocking POSIX file descriptor: a tty in
// raw mode, a pty, or a UNIX or TCP socket (open one with open_link()).
#include "vf/hal/serial_port.hpp"

namespace vf::board::host {

class PosixSerialPort final : public hal::SerialPort {
 public:
  PosixSerialPort() = default;
  explicit PosixSerialPort(int fd) { attach(fd); }
  // Takes the descriptor and makes it non-blocking (a tick must never wait
  // for bytes); closes a previous one.
  void attach(int fd);
  void close();
  int fd() const { return fd_; }
  // The peer hung up (read returned end of file) or an I/O error occurred.
  bool closed() const { return closed_; }

  std::size_t read(std::uint8_t* data, std::size_t capacity) override;
  std::size_t write(const std::uint8_t* data, std::size_t size) override;
  bool take_overrun() override { return false; }  // the kernel buffers; nothing to report

  ~PosixSerialPort() { close(); }
  PosixSerialPort(const PosixSerialPort&) = delete;
  PosixSerialPort& operator=(const PosixSerialPort&) = delete;

 private:
  int fd_ = -1;
  bool closed_ = false;
};

}  // namespace vf::board::host
