/* ARM MPS2 with the AN386 image (Cortex-M4F), as QEMU's mps2-an386 models it:
 * code in the first 4 MiB at 0, RAM 4 MiB at 0x20000000 (toolchain-notes). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
/* Generous: the benchmark's main keeps several whole configurations. */
VF_STACK_SIZE = 32K;
INCLUDE cortex_m_sections.ld
