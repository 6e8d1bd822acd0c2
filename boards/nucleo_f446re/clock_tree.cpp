#include "clock_tree.hpp"

#include "stm32f4.hpp"

namespace vf::stm32f4 {
namespace {

// PLL: f_vco = f_in / M * N, SYSCLK = f_vco / P (RM0390 6.3.2). The VCO input
// f_in / M must be 1-2 MHz: 2 MHz from both sources.
constexpr std::uint32_t kPllN = 180;  // 2 MHz * 180 = 360 MHz VCO
constexpr std::uint32_t kPllPDiv2 = 0;  // P = 2 -> 180 MHz
constexpr std::uint32_t kPllQ = 8;    // 45 MHz (no USB here)
constexpr std::uint32_t kPllR = 2;
constexpr std::uint32_t kPllMHse = 4;   // 8 MHz MCO
constexpr std::uint32_t kPllMHsi = 8;   // 16 MHz HSI
constexpr std::uint32_t kFlashLatency180MHz = 5;  // RM0390 table 5, 2.7-3.6 V

bool is_set(std::uintptr_t address, std::uint32_t bits) { return (reg32(address) & bits) == bits; }

}  // namespace

Clocks start_clock_tree() {
  Clocks clocks;
  clocks.sysclk_hz = clocks.pclk1_hz = clocks.pclk2_hz = kHsiHz;
  clocks.tim_apb1_hz = clocks.tim_apb2_hz = kHsiHz;
  const std::uintptr_t rcc_cr = kRcc + rcc::kCr;

  reg32(kRcc + rcc::kApb1Enr) |= rcc::kApb1Pwr;
  reg32(kPwr + pwr::kCr) |= pwr::kCrVosScale1;

  reg32(rcc_cr) |= rcc::kCrHseByp | rcc::kCrHseOn;
  clocks.hse = wait_until([&] { return is_set(rcc_cr, rcc::kCrHseRdy); });
  if (!clocks.hse) reg32(rcc_cr) &= ~(rcc::kCrHseOn | rcc::kCrHseByp);

  reg32(kRcc + rcc::kPllCfgr) = (clocks.hse ? kPllMHse : kPllMHsi) | (kPllN << 6) | (kPllPDiv2 << 16) |
                                (clocks.hse ? rcc::kPllCfgrSrcHse : 0U) | (kPllQ << 24) | (kPllR << 28);
  reg32(rcc_cr) |= rcc::kCrPllOn;
  if (!wait_until([&] { return is_set(rcc_cr, rcc::kCrPllRdy); })) return clocks;

  // Over-drive before raising the frequency above 168 MHz (RM0390 5.1.4).
  reg32(kPwr + pwr::kCr) |= pwr::kCrOdEn;
  if (!wait_until([] { return is_set(kPwr + pwr::kCsr, pwr::kCsrOdRdy); })) return clocks;
  reg32(kPwr + pwr::kCr) |= pwr::kCrOdSwEn;
  if (!wait_until([] { return is_set(kPwr + pwr::kCsr, pwr::kCsrOdSwRdy); })) return clocks;

  // Wait states first, checked by reading back (RM0390 3.4.1).
  reg32(kFlash + flash::kAcr) = kFlashLatency180MHz | flash::kAcrPrften | flash::kAcrIcen | flash::kAcrDcen;
  if ((reg32(kFlash + flash::kAcr) & 0xFU) != kFlashLatency180MHz) return clocks;

  reg32(kRcc + rcc::kCfgr) = rcc::kCfgrPpre1Div4 | rcc::kCfgrPpre2Div2 | rcc::kCfgrSwPll;
  if (!wait_until([] { return (reg32(kRcc + rcc::kCfgr) & rcc::kCfgrSwsMask) == rcc::kCfgrSwsPll; })) {
    return clocks;
  }
  clocks.sysclk_hz = kFullSpeedHz;
  clocks.pclk1_hz = kFullSpeedHz / 4;
  clocks.pclk2_hz = kFullSpeedHz / 2;
  clocks.tim_apb1_hz = 2 * clocks.pclk1_hz;
  clocks.tim_apb2_hz = 2 * clocks.pclk2_hz;
  clocks.full_speed = true;
  return clocks;
}

}  // namespace vf::stm32f4
