#pragma once
// NUCLEO-F446RE pin assignment (UM1724 pinout, RM0390/datasheet AF table).
#include "stm32f4.hpp"

namespace vf::nucleo_f446re::pins {

struct Pin {
  std::uintptr_t port;
  unsigned pin;
};
struct AltPin {
  std::uintptr_t port;
  unsigned pin;
  std::uint32_t af;
};

// Quadrature encoders, A/B per axis (timer channels 1/2).
constexpr AltPin kEncoderXA{stm32f4::kGpioA, 0, 1}, kEncoderXB{stm32f4::kGpioA, 1, 1};  // TIM2
constexpr AltPin kEncoderYA{stm32f4::kGpioB, 4, 2}, kEncoderYB{stm32f4::kGpioB, 5, 2};  // TIM3
constexpr AltPin kEncoderZA{stm32f4::kGpioB, 6, 2}, kEncoderZB{stm32f4::kGpioB, 7, 2};  // TIM4

// PWM to the three H-bridges: TIM1 CH1-CH3.
constexpr AltPin kPwm[3] = {{stm32f4::kGpioA, 8, 1}, {stm32f4::kGpioA, 9, 1}, {stm32f4::kGpioA, 10, 1}};
// Direction per bridge, the shared bridge enable, and the brake.
constexpr Pin kDirection[3] = {{stm32f4::kGpioC, 6}, {stm32f4::kGpioC, 7}, {stm32f4::kGpioC, 8}};
constexpr Pin kBridgeEnable{stm32f4::kGpioC, 9};
constexpr Pin kBrake{stm32f4::kGpioC, 10};

// Force transducer amplifier outputs (analog): ADC1 IN4, IN6, IN7, IN8, IN9, IN15.
constexpr Pin kForce[6] = {{stm32f4::kGpioA, 4}, {stm32f4::kGpioA, 6}, {stm32f4::kGpioA, 7},
                           {stm32f4::kGpioB, 0}, {stm32f4::kGpioB, 1}, {stm32f4::kGpioC, 5}};
constexpr std::uint32_t kForceAdcChannel[6] = {4, 6, 7, 8, 9, 15};

// Host link: USART2 to the ST-LINK virtual COM port.
constexpr AltPin kHostTx{stm32f4::kGpioA, 2, 7}, kHostRx{stm32f4::kGpioA, 3, 7};

// HIL link (docs/hil.md): USART1, PA9 TX and PA10 RX (Arduino D8 and D2),
// to a 3.3 V USB-serial adapter.
constexpr AltPin kHilTx{stm32f4::kGpioA, 9, 7}, kHilRx{stm32f4::kGpioA, 10, 7};

// LD2, the user LED.
constexpr Pin kLed{stm32f4::kGpioA, 5};

inline void configure(const AltPin& p) { stm32f4::gpio::set_alternate(p.port, p.pin, p.af); }
inline void configure_output(const Pin& p, bool level) {
  stm32f4::gpio::write(p.port, p.pin, level);
  stm32f4::gpio::set_mode(p.port, p.pin, stm32f4::gpio::Mode::Output);
}

}  // namespace vf::nucleo_f446re::pins
