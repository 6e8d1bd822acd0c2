#include "drivers.hpp"
#include "pins.hpp"

#include <cstring>

namespace vf::stm32f4 {
namespace {

namespace pins = nucleo_f446re::pins;
// USART2 on DMA1, channel 4: RX stream 5, TX stream 6 (RM0390 table 28).
constexpr unsigned kRxStreamIndex = 5;
constexpr unsigned kTxStreamIndex = 6;
constexpr std::uintptr_t kRxStream = dma::stream(kDma1, kRxStreamIndex);
constexpr std::uintptr_t kTxStream = dma::stream(kDma1, kTxStreamIndex);
constexpr std::uint32_t kUsartChannel = 4;

// UsartDmaLink's buffers (one link per USART, and only USART2 has streams
// here): zero-initialised, so in .bss.
std::uint8_t g_rx[UsartDmaLink::kRxBytes];
std::uint8_t g_tx[2][UsartDmaLink::kTxBytes];

std::uint32_t address_of(const volatile void* p) {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace

// --- Usart: the register-level core ---------------------------------------

void Usart::init(std::uint32_t pclk_hz, std::uint32_t baud) {
  reg32(base_ + usart::kCr1) = 0;
  reg32(base_ + usart::kBrr) = brr(pclk_hz, baud);
  reg32(base_ + usart::kCr1) = usart::kCr1Ue | usart::kCr1Te | usart::kCr1Re;  // 8N1
}

bool Usart::write_byte(std::uint8_t byte) {
  if ((reg32(base_ + usart::kSr) & usart::kSrTxe) == 0U) return false;
  reg32(base_ + usart::kDr) = byte;
  return true;
}

bool Usart::read_byte(std::uint8_t* byte) {
  if ((reg32(base_ + usart::kSr) & usart::kSrRxne) == 0U) return false;
  *byte = static_cast<std::uint8_t>(reg32(base_ + usart::kDr) & 0xFFU);
  return true;
}

bool Usart::take_overrun() {
  if ((reg32(base_ + usart::kSr) & usart::kSrOre) == 0U) return false;
  // ORE clears by reading SR then DR (RM0390 25.6.1).
  const std::uint32_t discarded = reg32(base_ + usart::kDr);
  (void)discarded;
  return true;
}

// --- UsartDmaLink: the host link -------------------------------------------

void UsartDmaLink::init(std::uint32_t pclk_hz, std::uint32_t baud) {
  reg32(kRcc + rcc::kAhb1Enr) |= rcc::kAhb1GpioA | rcc::kAhb1Dma1;
  reg32(kRcc + rcc::kApb1Enr) |= rcc::kApb1Usart2;
  pins::configure(pins::kHostTx);
  pins::configure(pins::kHostRx);
  usart_ = Usart(kUsart2);
  usart_.init(pclk_hz, baud);

  reg32(kRxStream + dma::kSxCr) = 0;
  (void)wait_until([] { return (reg32(kRxStream + dma::kSxCr) & dma::kCrEn) == 0U; }, 1000);
  dma::clear_flags(kDma1, kRxStreamIndex);
  reg32(kRxStream + dma::kSxPar) = static_cast<std::uint32_t>(usart_.base() + usart::kDr);
  reg32(kRxStream + dma::kSxM0ar) = address_of(g_rx);
  reg32(kRxStream + dma::kSxNdtr) = kRxBytes;
  reg32(kRxStream + dma::kSxCr) =
      dma::cr_channel(kUsartChannel) | dma::kCrPlHigh | dma::kCrMinc | dma::kCrCirc | dma::kCrEn;

  reg32(kTxStream + dma::kSxCr) = 0;
  reg32(kTxStream + dma::kSxPar) = static_cast<std::uint32_t>(usart_.base() + usart::kDr);
  reg32(usart_.base() + usart::kCr3) = usart::kCr3Dmar | usart::kCr3Dmat;
}

std::size_t UsartDmaLink::read(std::uint8_t* data, std::size_t capacity) {
  kick_tx();
  // The DMA's write position: NDTR counts down from kRxBytes, wrapping.
  const std::size_t head = kRxBytes - (reg32(kRxStream + dma::kSxNdtr) & 0xFFFFU);
  std::size_t n = 0;
  while (n < capacity && rx_tail_ != head % kRxBytes) {
    data[n++] = g_rx[rx_tail_];
    rx_tail_ = (rx_tail_ + 1U) % kRxBytes;
  }
  // A full lap between two reads cannot be seen from NDTR alone; the
  // runtime reads every tick, and 256 bytes take 2.8 ms at 921,600 baud.
  return n;
}

void UsartDmaLink::kick_tx() {
  if (tx_busy_) {
    if ((dma::flags(kDma1, kTxStreamIndex) & (dma::kFlagTc | dma::kFlagTe)) == 0U) return;
    tx_busy_ = false;
  }
  if (tx_fill_ == 0) return;
  dma::clear_flags(kDma1, kTxStreamIndex);
  reg32(kTxStream + dma::kSxM0ar) = address_of(g_tx[tx_back_]);
  reg32(kTxStream + dma::kSxNdtr) = static_cast<std::uint32_t>(tx_fill_);
  reg32(kTxStream + dma::kSxCr) =
      dma::cr_channel(kUsartChannel) | dma::kCrDirMemToPeriph | dma::kCrMinc | dma::kCrEn;
  tx_busy_ = true;
  tx_back_ ^= 1U;  // fill the other buffer while this one goes out
  tx_fill_ = 0;
}

std::size_t UsartDmaLink::write(const std::uint8_t* data, std::size_t size) {
  const std::size_t n = size < kTxBytes - tx_fill_ ? size : kTxBytes - tx_fill_;
  std::memcpy(&g_tx[tx_back_][tx_fill_], data, n);
  tx_fill_ += n;
  kick_tx();
  return n;
}

bool UsartDmaLink::take_overrun() { return usart_.take_overrun(); }

void PolledUsartLink::init(std::uint32_t pclk2_hz, std::uint32_t baud) {
  reg32(kRcc + rcc::kAhb1Enr) |= rcc::kAhb1GpioA;
  reg32(kRcc + rcc::kApb2Enr) |= rcc::kApb2Usart1;
  pins::configure(pins::kHilTx);
  pins::configure(pins::kHilRx);
  usart_ = Usart(kUsart1);
  usart_.init(pclk2_hz, baud);
}

std::size_t PolledUsartLink::read(std::uint8_t* data, std::size_t capacity) {
  std::size_t n = 0;
  while (n < capacity && usart_.read_byte(data + n)) ++n;
  return n;
}

std::size_t PolledUsartLink::write(const std::uint8_t* data, std::size_t size) {
  std::size_t n = 0;
  while (n < size && usart_.write_byte(data[n])) ++n;
  return n;
}

}  // namespace vf::stm32f4
