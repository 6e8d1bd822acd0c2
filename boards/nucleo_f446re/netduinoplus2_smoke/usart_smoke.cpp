// USART smoke test on QEMU netduinoplus2 (an STM32F405 with the F446's USART
// block): the board's register-level Usart, on USART1, sends a greeting,
// echoes what arrives, and reports through semihosting. QEMU models neither
// the RCC (so the clock tree falls back to HSI after its bounded polls) nor
// the DMA controller, so this covers the USART core, not UsartDmaLink.
#include "clock_tree.hpp"
#include "drivers.hpp"
#include "stm32f4.hpp"

#include "vf/cortex_m/semihosting.hpp"

#include <cstddef>

namespace {

constexpr std::uint32_t kBaud = 115'200;
constexpr std::uint32_t kMaxPolls = 2'000'000;
// Each poll is an emulated register access (about 1 us under QEMU): long
// enough for the test driver's line, which it repeats every 0.2 s, short
// enough to fail in seconds when nothing comes.
constexpr std::uint32_t kMaxRxPolls = 5'000'000;

bool send(vf::stm32f4::Usart& usart, const char* text) {
  for (const char* p = text; *p != '\0'; ++p) {
    const auto byte = static_cast<std::uint8_t>(*p);
    if (!vf::stm32f4::wait_until([&] { return usart.write_byte(byte); }, kMaxPolls)) return false;
  }
  return true;
}

}  // namespace

int main() {
  const vf::stm32f4::Clocks clocks = vf::stm32f4::start_clock_tree();
  vf::semihost::write(clocks.full_speed ? "smoke clock tree: 180 MHz\n"
                                        : "smoke clock tree: RCC did not answer, staying on HSI (expected under QEMU)\n");
  vf::stm32f4::Usart usart(vf::stm32f4::kUsart1);
  usart.init(clocks.pclk2_hz, kBaud);
  bool ok = send(usart, "vfcore usart smoke: tx ok\n");

  // Echo one line. Lines start with '>': bytes that reach QEMU's USART
  // before the receiver is enabled are dropped, so the first line may come
  // in cut; the driver repeats it.
  char line[64];
  std::size_t n = 0;
  bool in_line = false;
  for (std::uint32_t polls = 0; polls < kMaxRxPolls && n + 1 < sizeof line; ++polls) {
    std::uint8_t byte = 0;
    if (!usart.read_byte(&byte)) continue;
    if (byte == '>') {
      in_line = true;
      n = 0;
    } else if (in_line && byte == '\n') {
      break;
    } else if (in_line) {
      line[n++] = static_cast<char>(byte);
    }
  }
  line[n] = '\0';
  ok = send(usart, "echo: ") && send(usart, line) && send(usart, "\n") && ok;
  vf::semihost::write("smoke rx bytes=");
  vf::semihost::write_unsigned(n);
  vf::semihost::write(ok ? "\nsmoke PASS\n" : "\nsmoke FAIL (TX never empty)\n");
  vf::semihost::exit(ok && n > 0 ? 0 : 1);
}
