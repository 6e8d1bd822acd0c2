#include "drivers.hpp"
#include "pins.hpp"

namespace vf::stm32f4 {
namespace {

namespace pins = nucleo_f446re::pins;
constexpr std::uintptr_t kTimers[hal::kAxisCount] = {kTim2, kTim3, kTim4};

void start_encoder_timer(std::uintptr_t t) {
  reg32(t + tim::kCr1) = 0;
  // CC1S = CC2S = 01: IC1 on TI1, IC2 on TI2; input filter 0b0011 (8
  // samples at f_CK_INT) against edge noise on long encoder cables.
  reg32(t + tim::kCcmr1) = (1U << 0) | (3U << 4) | (1U << 8) | (3U << 12);
  reg32(t + tim::kCcer) = 0;  // both polarities non-inverted
  reg32(t + tim::kSmcr) = tim::kSmcrEncoderMode3;
  reg32(t + tim::kArr) = 0xFFFFU;  // 16 bits on every timer (TIM2 would count 32)
  reg32(t + tim::kCnt) = 0;
  reg32(t + tim::kCr1) = tim::kCr1Cen;
}

}  // namespace

void TimerEncoders::init() {
  reg32(kRcc + rcc::kAhb1Enr) |= rcc::kAhb1GpioA | rcc::kAhb1GpioB;
  reg32(kRcc + rcc::kApb1Enr) |= rcc::kApb1Tim2 | rcc::kApb1Tim3 | rcc::kApb1Tim4;
  const pins::AltPin encoder_pins[] = {pins::kEncoderXA, pins::kEncoderXB, pins::kEncoderYA,
                                       pins::kEncoderYB, pins::kEncoderZA, pins::kEncoderZB};
  for (const pins::AltPin& p : encoder_pins) pins::configure(p);
  for (std::uintptr_t t : kTimers) start_encoder_timer(t);
}

std::uint8_t TimerEncoders::read(std::uint32_t (&counts)[hal::kAxisCount]) {
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) counts[i] = reg32(kTimers[i] + tim::kCnt) & 0xFFFFU;
  return hal::kEncoderOk;
}

}  // namespace vf::stm32f4
