#include "cmsdk_watchdog.hpp"

#include "board.hpp"
#include "vf/cortex_m/registers.hpp"

namespace vf::mps2 {
namespace {
constexpr std::uintptr_t kLoad = 0x000, kCtrl = 0x008, kIntClr = 0x00C, kLock = 0xC00;
constexpr std::uint32_t kUnlock = 0x1ACCE551U;
constexpr std::uint32_t kCtrlIntEn = 1U << 0, kCtrlResEn = 1U << 1;
volatile std::uint32_t& reg(std::uintptr_t offset) { return cortex_m::reg32(board::kWatchdogBase + offset); }
}  // namespace

void CmsdkWatchdog::init(std::uint32_t timeout_clocks) {
  reg(kLock) = kUnlock;
  reg(kLoad) = timeout_clocks / 2U;  // reset at the second expiry
  reg(kCtrl) = kCtrlIntEn | kCtrlResEn;
  reg(kLock) = 0;  // locked again: a stray write cannot stop it
}

void CmsdkWatchdog::kick() {
  reg(kLock) = kUnlock;
  reg(kIntClr) = 1;
  reg(kLock) = 0;
}

}  // namespace vf::mps2
