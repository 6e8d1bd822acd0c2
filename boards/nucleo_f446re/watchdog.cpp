#include "drivers.hpp"
#include "stm32f4.hpp"

namespace vf::stm32f4 {
namespace {
// LSI = 32 kHz nominal; prescaler /4 (PR = 0) gives 8 kHz, so a reload of
// 400 is 50 ms.
constexpr std::uint32_t kPrescalerDiv4 = 0;
constexpr std::uint32_t kReload = 400;
}  // namespace

void IndependentWatchdog::init() {
  caused_reset_ = (reg32(kRcc + rcc::kCsr) & rcc::kCsrIwdgRstf) != 0U;
  reg32(kRcc + rcc::kCsr) |= rcc::kCsrRmvf;  // clear the reset flags for next time
  reg32(kIwdg + iwdg::kKr) = iwdg::kKeyStart;  // starts the LSI too
  reg32(kIwdg + iwdg::kKr) = iwdg::kKeyUnlock;
  reg32(kIwdg + iwdg::kPr) = kPrescalerDiv4;
  reg32(kIwdg + iwdg::kRlr) = kReload;
  (void)wait_until([] { return (reg32(kIwdg + iwdg::kSr) & iwdg::kSrBusy) == 0U; }, 100'000);
  reg32(kIwdg + iwdg::kKr) = iwdg::kKeyReload;
}

void IndependentWatchdog::kick() { reg32(kIwdg + iwdg::kKr) = iwdg::kKeyReload; }

}  // namespace vf::stm32f4
