/* STM32F446RE: 512 KiB flash at 0x08000000, 128 KiB SRAM (SRAM1 112 KiB +
 * SRAM2 16 KiB, contiguous) at 0x20000000 (RM0390 2.2). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 512K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
/* Configuring the runtime copies whole fixture configurations (a few KiB
 * each) on the stack; the tick itself needs about 1.4 KiB (docs/benchmarks.md). */
VF_STACK_SIZE = 16K;
INCLUDE cortex_m_sections.ld
