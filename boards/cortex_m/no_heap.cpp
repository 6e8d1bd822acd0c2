// Link-time heap trap for firmware images (after modm's no_heap.c): the
// allocator's only way to memory, _sbrk, is defined here in a section that
// cortex_m_sections.ld discards. Anything that pulls in malloc, operator new
// or exception allocation (__cxa_allocate_exception calls malloc) then fails
// to link, and the linker's message names the section below:
//   `_sbrk_r' referenced in section `.text._malloc_r' of libc_nano.a(...):
//   defined in discarded section `.error.vfcore_firmware_must_not_use_the_heap...'
// Test images (*-tests.elf) do not link this file.
#include <cstddef>

#define VF_NO_HEAP_SECTION \
  __attribute__((section(".error.vfcore_firmware_must_not_use_the_heap__malloc_new_or_exceptions_linked")))

extern "C" {

VF_NO_HEAP_SECTION void* _sbrk(std::ptrdiff_t) { return nullptr; }
VF_NO_HEAP_SECTION void* _sbrk_r(void*, std::ptrdiff_t) { return nullptr; }

}  // extern "C"
