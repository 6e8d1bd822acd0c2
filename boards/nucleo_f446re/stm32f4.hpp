#pragma once
// The STM32F446 registers the board's drivers use, from the reference manual
// RM0390 (section numbers in comments). Only what is used is named here.
#include "vf/cortex_m/registers.hpp"

#include <cstdint>

namespace vf::stm32f4 {

using cortex_m::reg32;

// Memory map (RM0390 2.2.2).
constexpr std::uintptr_t kTim2 = 0x40000000U;
constexpr std::uintptr_t kTim3 = 0x40000400U;
constexpr std::uintptr_t kTim4 = 0x40000800U;
constexpr std::uintptr_t kIwdg = 0x40003000U;
constexpr std::uintptr_t kUsart2 = 0x40004400U;
constexpr std::uintptr_t kPwr = 0x40007000U;
constexpr std::uintptr_t kTim1 = 0x40010000U;
constexpr std::uintptr_t kUsart1 = 0x40011000U;
constexpr std::uintptr_t kAdc1 = 0x40012000U;
constexpr std::uintptr_t kAdcCommon = 0x40012300U;
constexpr std::uintptr_t kGpioA = 0x40020000U;
constexpr std::uintptr_t kGpioB = 0x40020400U;
constexpr std::uintptr_t kGpioC = 0x40020800U;
constexpr std::uintptr_t kRcc = 0x40023800U;
constexpr std::uintptr_t kFlash = 0x40023C00U;
constexpr std::uintptr_t kDma1 = 0x40026000U;
constexpr std::uintptr_t kDma2 = 0x40026400U;

// RCC (RM0390 6.3).
namespace rcc {
constexpr std::uintptr_t kCr = 0x00, kPllCfgr = 0x04, kCfgr = 0x08, kAhb1Enr = 0x30,
                         kApb1Enr = 0x40, kApb2Enr = 0x44, kCsr = 0x74;
constexpr std::uint32_t kCrHseOn = 1U << 16, kCrHseRdy = 1U << 17, kCrHseByp = 1U << 18,
                        kCrPllOn = 1U << 24, kCrPllRdy = 1U << 25;
constexpr std::uint32_t kPllCfgrSrcHse = 1U << 22;
constexpr std::uint32_t kCfgrSwPll = 2U, kCfgrSwsMask = 3U << 2, kCfgrSwsPll = 2U << 2;
constexpr std::uint32_t kCfgrPpre1Div4 = 5U << 10, kCfgrPpre2Div2 = 4U << 13;
constexpr std::uint32_t kAhb1GpioA = 1U << 0, kAhb1GpioB = 1U << 1, kAhb1GpioC = 1U << 2,
                        kAhb1Dma1 = 1U << 21, kAhb1Dma2 = 1U << 22;
constexpr std::uint32_t kApb1Tim2 = 1U << 0, kApb1Tim3 = 1U << 1, kApb1Tim4 = 1U << 2,
                        kApb1Usart2 = 1U << 17, kApb1Pwr = 1U << 28;
constexpr std::uint32_t kApb2Tim1 = 1U << 0, kApb2Usart1 = 1U << 4, kApb2Adc1 = 1U << 8;
constexpr std::uint32_t kCsrRmvf = 1U << 24, kCsrIwdgRstf = 1U << 29;
}  // namespace rcc

// PWR (RM0390 5.4): voltage scale 1 and over-drive, needed above 168 MHz.
namespace pwr {
constexpr std::uintptr_t kCr = 0x00, kCsr = 0x04;
constexpr std::uint32_t kCrVosScale1 = 3U << 14, kCrOdEn = 1U << 16, kCrOdSwEn = 1U << 17;
constexpr std::uint32_t kCsrOdRdy = 1U << 16, kCsrOdSwRdy = 1U << 17;
}  // namespace pwr

// FLASH (RM0390 3.8.1).
namespace flash {
constexpr std::uintptr_t kAcr = 0x00;
constexpr std::uint32_t kAcrPrften = 1U << 8, kAcrIcen = 1U << 9, kAcrDcen = 1U << 10;
}  // namespace flash

// GPIO (RM0390 7.4).
namespace gpio {
constexpr std::uintptr_t kModer = 0x00, kOspeedr = 0x08, kPupdr = 0x0C, kIdr = 0x10,
                         kOdr = 0x14, kBsrr = 0x18, kAfrl = 0x20, kAfrh = 0x24;
enum class Mode : std::uint32_t { Input = 0, Output = 1, Alternate = 2, Analog = 3 };

inline void set_mode(std::uintptr_t port, unsigned pin, Mode mode) {
  const std::uint32_t shift = 2U * pin;
  reg32(port + kModer) = (reg32(port + kModer) & ~(3U << shift)) | (static_cast<std::uint32_t>(mode) << shift);
}
inline void set_alternate(std::uintptr_t port, unsigned pin, std::uint32_t af) {
  const std::uintptr_t r = port + (pin < 8U ? kAfrl : kAfrh);
  const std::uint32_t shift = 4U * (pin % 8U);
  reg32(r) = (reg32(r) & ~(0xFU << shift)) | (af << shift);
  set_mode(port, pin, Mode::Alternate);
}
inline void set_high_speed(std::uintptr_t port, unsigned pin) {
  reg32(port + kOspeedr) |= 2U << (2U * pin);
}
// BSRR: one write sets or resets a pin without a read-modify-write race.
inline void write(std::uintptr_t port, unsigned pin, bool high) {
  reg32(port + kBsrr) = high ? (1U << pin) : (1U << (pin + 16U));
}
}  // namespace gpio

// General-purpose and advanced timers (RM0390 16.4, 17.4, 18.4).
namespace tim {
constexpr std::uintptr_t kCr1 = 0x00, kSmcr = 0x08, kDier = 0x0C, kSr = 0x10, kEgr = 0x14,
                         kCcmr1 = 0x18, kCcmr2 = 0x1C, kCcer = 0x20, kCnt = 0x24, kPsc = 0x28,
                         kArr = 0x2C, kCcr1 = 0x34, kCcr2 = 0x38, kCcr3 = 0x3C, kBdtr = 0x44;
constexpr std::uint32_t kCr1Cen = 1U << 0, kCr1Arpe = 1U << 7;
constexpr std::uint32_t kSmcrEncoderMode3 = 3U;  // count on both edges of TI1 and TI2
constexpr std::uint32_t kEgrUg = 1U << 0;
constexpr std::uint32_t kBdtrMoe = 1U << 15;
}  // namespace tim

// ADC (RM0390 13.13).
namespace adc {
constexpr std::uintptr_t kSr = 0x00, kCr1 = 0x04, kCr2 = 0x08, kSmpr1 = 0x0C, kSmpr2 = 0x10,
                         kSqr1 = 0x2C, kSqr2 = 0x30, kSqr3 = 0x34, kDr = 0x4C;
constexpr std::uintptr_t kCommonCcr = 0x04;
constexpr std::uint32_t kSrOvr = 1U << 5;
constexpr std::uint32_t kCr1Scan = 1U << 8;
constexpr std::uint32_t kCr2Adon = 1U << 0, kCr2Dma = 1U << 8, kCr2Dds = 1U << 9,
                        kCr2Swstart = 1U << 30;
constexpr std::uint32_t kCcrAdcPreDiv4 = 1U << 16;
}  // namespace adc

// DMA (RM0390 9.5). Stream s registers at 0x10 + 0x18 s.
namespace dma {
constexpr std::uintptr_t kLisr = 0x00, kHisr = 0x04, kLifcr = 0x08, kHifcr = 0x0C;
constexpr std::uintptr_t stream(std::uintptr_t controller, unsigned s) { return controller + 0x10U + 0x18U * s; }
constexpr std::uintptr_t kSxCr = 0x00, kSxNdtr = 0x04, kSxPar = 0x08, kSxM0ar = 0x0C;
constexpr std::uint32_t kCrEn = 1U << 0, kCrDirMemToPeriph = 1U << 6, kCrCirc = 1U << 8,
                        kCrMinc = 1U << 10, kCrPsize16 = 1U << 11, kCrMsize16 = 1U << 13,
                        kCrPlHigh = 2U << 16;
constexpr std::uint32_t cr_channel(std::uint32_t ch) { return ch << 25; }
// The bit offset of stream s's flags inside LISR/HISR (and LIFCR/HIFCR).
constexpr unsigned flag_shift(unsigned s) {
  constexpr unsigned kShift[4] = {0, 6, 16, 22};
  return kShift[s % 4U];
}
constexpr std::uint32_t kFlagTc = 1U << 5, kFlagTe = 1U << 3, kFlagAll = 0x3DU;
inline std::uint32_t flags(std::uintptr_t controller, unsigned s) {
  return (reg32(controller + (s < 4U ? kLisr : kHisr)) >> flag_shift(s)) & kFlagAll;
}
inline void clear_flags(std::uintptr_t controller, unsigned s) {
  reg32(controller + (s < 4U ? kLifcr : kHifcr)) = kFlagAll << flag_shift(s);
}
}  // namespace dma

// USART (RM0390 25.6).
namespace usart {
constexpr std::uintptr_t kSr = 0x00, kDr = 0x04, kBrr = 0x08, kCr1 = 0x0C, kCr3 = 0x14;
constexpr std::uint32_t kSrOre = 1U << 3, kSrRxne = 1U << 5, kSrTc = 1U << 6, kSrTxe = 1U << 7;
constexpr std::uint32_t kCr1Re = 1U << 2, kCr1Te = 1U << 3, kCr1Ue = 1U << 13;
constexpr std::uint32_t kCr3Dmar = 1U << 6, kCr3Dmat = 1U << 7;
}  // namespace usart

// IWDG (RM0390 19.4).
namespace iwdg {
constexpr std::uintptr_t kKr = 0x00, kPr = 0x04, kRlr = 0x08, kSr = 0x0C;
constexpr std::uint32_t kKeyUnlock = 0x5555U, kKeyReload = 0xAAAAU, kKeyStart = 0xCCCCU;
constexpr std::uint32_t kSrBusy = 3U;  // PVU | RVU
}  // namespace iwdg

// Every busy-wait on the hardware is bounded: a peripheral that never
// answers (or an emulator that does not model it, like QEMU's RCC) must not
// hang the firmware. Returns false when `done` never became true.
template <typename Done>
bool wait_until(Done done, std::uint32_t max_polls = 1'000'000U) {
  for (std::uint32_t i = 0; i < max_polls; ++i) {
    if (done()) return true;
  }
  return false;
}

}  // namespace vf::stm32f4
