#include "drivers.hpp"
#include "pins.hpp"

namespace vf::stm32f4 {
namespace {

namespace pins = nucleo_f446re::pins;
constexpr std::uintptr_t kStream = dma::stream(kDma2, 0);  // ADC1: DMA2 stream 0, channel 0
constexpr unsigned kStreamIndex = 0;
constexpr std::int32_t kMidScale = 2048;  // 12-bit converter
constexpr std::uint16_t kFullScale = 4095;
// Sampling time 0b110 = 144 cycles: 6.4 us at ADCCLK = 90 MHz / 4 = 22.5 MHz,
// enough for the amplifier's output impedance; a scan of six channels takes
// 6 x (144 + 12) / 22.5 MHz = 42 us, well inside a 1 ms tick.
constexpr std::uint32_t kSampleTime = 6;

}  // namespace

void AdcDmaForce::init() {
  reg32(kRcc + rcc::kAhb1Enr) |= rcc::kAhb1GpioA | rcc::kAhb1GpioB | rcc::kAhb1GpioC | rcc::kAhb1Dma2;
  reg32(kRcc + rcc::kApb2Enr) |= rcc::kApb2Adc1;
  for (const pins::Pin& p : pins::kForce) gpio::set_mode(p.port, p.pin, gpio::Mode::Analog);

  reg32(kAdcCommon + adc::kCommonCcr) = adc::kCcrAdcPreDiv4;
  reg32(kAdc1 + adc::kCr1) = adc::kCr1Scan;  // 12-bit, scan the sequence
  std::uint32_t smpr1 = 0;
  std::uint32_t smpr2 = 0;
  std::uint32_t sqr3 = 0;
  static_assert(kChannels <= 6, "SQ1..SQ6 live in SQR3; more channels need SQR2");
  for (unsigned i = 0; i < kChannels; ++i) {
    const std::uint32_t ch = pins::kForceAdcChannel[i];
    if (ch >= 10) {
      smpr1 |= kSampleTime << (3U * (ch - 10U));
    } else {
      smpr2 |= kSampleTime << (3U * ch);
    }
    sqr3 |= ch << (5U * i);  // SQ1..SQ6
  }
  reg32(kAdc1 + adc::kSmpr1) = smpr1;
  reg32(kAdc1 + adc::kSmpr2) = smpr2;
  reg32(kAdc1 + adc::kSqr3) = sqr3;
  reg32(kAdc1 + adc::kSqr1) = static_cast<std::uint32_t>(kChannels - 1) << 20;  // L = count - 1
  reg32(kAdc1 + adc::kCr2) = adc::kCr2Adon | adc::kCr2Dma;
  start_scan();
}

void AdcDmaForce::start_scan() {
  reg32(kStream + dma::kSxCr) = 0;
  (void)wait_until([] { return (reg32(kStream + dma::kSxCr) & dma::kCrEn) == 0U; }, 1000);
  dma::clear_flags(kDma2, kStreamIndex);
  reg32(kAdc1 + adc::kSr) = 0;  // clear OVR/EOC; a DMA restart needs OVR clear
  reg32(kStream + dma::kSxPar) = static_cast<std::uint32_t>(kAdc1 + adc::kDr);
  reg32(kStream + dma::kSxM0ar) = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(samples_));
  reg32(kStream + dma::kSxNdtr) = kChannels;
  reg32(kStream + dma::kSxCr) = dma::cr_channel(0) | dma::kCrPlHigh | dma::kCrMsize16 | dma::kCrPsize16 |
                                dma::kCrMinc | dma::kCrEn;
  // Re-arm the ADC's DMA request (DMA bit toggled) and start the scan.
  reg32(kAdc1 + adc::kCr2) = adc::kCr2Adon;
  reg32(kAdc1 + adc::kCr2) = adc::kCr2Adon | adc::kCr2Dma | adc::kCr2Swstart;
  started_ = true;
}

std::uint8_t AdcDmaForce::read(std::int32_t (&codes)[hal::kMaxForceChannels]) {
  std::uint8_t status = hal::kForceOk;
  for (std::int32_t& c : codes) c = 0;
  const bool complete = started_ && (dma::flags(kDma2, kStreamIndex) & dma::kFlagTc) != 0U;
  if (!complete || (reg32(kAdc1 + adc::kSr) & adc::kSrOvr) != 0U) {
    status |= hal::kForceTimeout;
  } else {
    for (unsigned i = 0; i < kChannels; ++i) {
      const std::uint16_t s = samples_[i];
      if (s == 0U || s >= kFullScale) status |= hal::kForceSaturated;
      codes[i] = static_cast<std::int32_t>(s) - kMidScale;
    }
  }
  start_scan();
  return status;
}

}  // namespace vf::stm32f4
