#include "cmsdk_uart.hpp"

namespace vf::mps2 {
namespace {
constexpr std::uintptr_t kData = 0x0;
constexpr std::uintptr_t kState = 0x4;
constexpr std::uintptr_t kCtrl = 0x8;
constexpr std::uintptr_t kIntClear = 0xC;  // INTSTATUS on read, INTCLEAR on write
constexpr std::uintptr_t kBaudDiv = 0x10;
constexpr std::uint32_t kStateTxFull = 1U << 0;
constexpr std::uint32_t kStateRxFull = 1U << 1;
constexpr std::uint32_t kStateRxOverrun = 1U << 3;
constexpr std::uint32_t kCtrlTxEnable = 1U << 0;
constexpr std::uint32_t kCtrlRxEnable = 1U << 1;
constexpr std::uint32_t kCtrlRxInterruptEnable = 1U << 3;
constexpr std::uint32_t kIntAll = 0xFU;  // TX, RX, TX overrun, RX overrun
constexpr std::uint32_t kMinBaudDiv = 16;  // the TRM's lower limit
}  // namespace

void CmsdkUart::init(std::uint32_t peripheral_clock_hz, std::uint32_t baud) {
  const std::uint32_t div = baud == 0U ? kMinBaudDiv : peripheral_clock_hz / baud;
  reg(kCtrl) = 0;
  reg(kBaudDiv) = div < kMinBaudDiv ? kMinBaudDiv : div;
  reg(kCtrl) = kCtrlTxEnable | kCtrlRxEnable;
}

std::size_t CmsdkUart::write(const std::uint8_t* data, std::size_t size) {
  std::size_t n = 0;
  while (n < size && (reg(kState) & kStateTxFull) == 0U) reg(kData) = data[n++];
  return n;
}

std::size_t CmsdkUart::read(std::uint8_t* data, std::size_t capacity) {
  std::size_t n = 0;
  while (n < capacity && (reg(kState) & kStateRxFull) != 0U) {
    data[n++] = static_cast<std::uint8_t>(reg(kData) & 0xFFU);
  }
  return n;
}

void CmsdkUart::enable_rx_interrupt() { reg(kCtrl) = reg(kCtrl) | kCtrlRxInterruptEnable; }

void CmsdkUart::clear_interrupts() { reg(kIntClear) = kIntAll; }

bool CmsdkUart::rx_ready() const { return (reg(kState) & kStateRxFull) != 0U; }

bool CmsdkUart::take_overrun() {
  if ((reg(kState) & kStateRxOverrun) == 0U) return false;
  reg(kState) = kStateRxOverrun;
  return true;
}

void CmsdkUart::write_all(const std::uint8_t* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) done += write(data + done, size - done);
}

}  // namespace vf::mps2
