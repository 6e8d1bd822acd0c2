#pragma once
// A byte stream to the host or the HIL world. Both directions are
// non-blocking: a call moves what it can now and returns.
#include <cstddef>
#include <cstdint>

namespace vf::hal {

class SerialPort {
 public:
  // Copies up to `capacity` received bytes into `data`; returns how many.
  virtual std::size_t read(std::uint8_t* data, std::size_t capacity) = 0;
  // Queues up to `size` bytes for sending; returns how many were accepted.
  virtual std::size_t write(const std::uint8_t* data, std::size_t size) = 0;
  // True when received bytes were lost (hardware or buffer overrun) since the
  // last call; the call clears the flag.
  virtual bool take_overrun() = 0;

 protected:
  ~SerialPort() = default;
};

}  // namespace vf::hal
