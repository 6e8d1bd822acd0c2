#pragma once
// Memory-mapped register access and the Cortex-M4 system registers used by
// the boards (ARMv7-M Architecture Reference Manual, B3.2).
#include <cstdint>

namespace vf::cortex_m {

inline volatile std::uint32_t& reg32(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

constexpr std::uintptr_t kCpacr = 0xE000ED88U;       // coprocessor access control
constexpr std::uintptr_t kSysTickCtrl = 0xE000E010U;  // SYST_CSR
constexpr std::uintptr_t kSysTickLoad = 0xE000E014U;  // SYST_RVR
constexpr std::uintptr_t kSysTickVal = 0xE000E018U;   // SYST_CVR
constexpr std::uintptr_t kNvicIser = 0xE000E100U;     // NVIC_ISER0..7
constexpr std::uintptr_t kNvicIpr = 0xE000E400U;      // NVIC_IPR0.. (byte per IRQ)
constexpr std::uintptr_t kShpr3 = 0xE000ED20U;        // SysTick/PendSV priority
constexpr std::uintptr_t kVtor = 0xE000ED08U;
constexpr std::uintptr_t kIcsr = 0xE000ED04U;         // interrupt control and state
constexpr std::uint32_t kIcsrPendStSet = 1U << 26;    // SysTick exception pending

constexpr std::uint32_t kSysTickEnable = 1U << 0;
constexpr std::uint32_t kSysTickInterrupt = 1U << 1;
constexpr std::uint32_t kSysTickProcessorClock = 1U << 2;
constexpr std::uint32_t kSysTickMaxReload = 0x00FFFFFFU;

inline void enable_irq(unsigned irq) { reg32(kNvicIser + 4U * (irq / 32U)) = 1U << (irq % 32U); }

inline void set_irq_priority(unsigned irq, std::uint8_t priority) {
  *reinterpret_cast<volatile std::uint8_t*>(kNvicIpr + irq) = priority;
}

inline void enable_interrupts() { __asm__ volatile("cpsie i" ::: "memory"); }
inline void disable_interrupts() { __asm__ volatile("cpsid i" ::: "memory"); }
inline void wait_for_interrupt() { __asm__ volatile("wfi"); }

// SysTick interrupting every `reload + 1` processor clocks (ARMv7-M B3.3).
inline void start_systick(std::uint32_t period_clocks, bool interrupt) {
  reg32(kSysTickCtrl) = 0;
  reg32(kSysTickLoad) = period_clocks - 1U;
  reg32(kSysTickVal) = 0;
  reg32(kSysTickCtrl) =
      kSysTickEnable | kSysTickProcessorClock | (interrupt ? kSysTickInterrupt : 0U);
}

}  // namespace vf::cortex_m
