# CI check: no firmware ELF holds heap or exception symbols.
#   cmake -DNM=<arm-none-eabi-nm> -DDIR=<build dir> -P check-elf-symbols.cmake
# Every *.elf under DIR is a firmware image except *-tests.elf (on-target test
# images, whose runner allocates its own bookkeeping). Fails when a firmware
# image defines or references any symbol below, or when there is no firmware
# image at all (the check would prove nothing).
if(NOT NM OR NOT DIR)
  message(FATAL_ERROR "usage: cmake -DNM=<nm> -DDIR=<dir> -P check-elf-symbols.cmake")
endif()

set(forbidden
  "malloc|_malloc_r|calloc|_calloc_r|realloc|_realloc_r|_sbrk|_sbrk_r|sbrk"
  "|_Znwj|_Znaj|_ZnwjRKSt9nothrow_t|_ZnajRKSt9nothrow_t"       # operator new, new[]
  "|_ZnwjSt11align_val_t[A-Za-z0-9_]*|_ZnajSt11align_val_t[A-Za-z0-9_]*"  # (placement new, _ZnwjPv, allocates nothing)
  "|__cxa_allocate_exception|__cxa_throw|__cxa_rethrow|__cxa_begin_catch"
  "|__cxa_end_catch|__gxx_personality_v0|_Unwind_[A-Za-z_]+"
  "|__aeabi_unwind_cpp_pr[0-2]")
string(JOIN "" forbidden_alternatives ${forbidden})
set(pattern "^[ \t]*[0-9a-fA-F]*[ \t]*[A-Za-z][ \t]+(${forbidden_alternatives})$")

file(GLOB_RECURSE elfs "${DIR}/*.elf")
set(firmware_count 0)
set(failed "")
foreach(elf IN LISTS elfs)
  get_filename_component(name "${elf}" NAME)
  if(name MATCHES "-tests\\.elf$")
    continue()
  endif()
  # The probes are built only by the trap tests, which expect them to fail;
  # the packaging checks build docs/examples/consumer, which is not ours.
  if(name MATCHES "^vf_probe_" OR elf MATCHES "/packaging_[a-z]+/")
    continue()
  endif()
  math(EXPR firmware_count "${firmware_count} + 1")
  execute_process(COMMAND "${NM}" "${elf}" OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    list(APPEND failed "${name}: ${NM} failed (${rc})")
    continue()
  endif()
  string(REPLACE "\n" ";" lines "${symbols}")
  set(hits "")
  foreach(line IN LISTS lines)
    if(line MATCHES "${pattern}")
      list(APPEND hits "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  if(hits)
    list(JOIN hits ", " hit_text)
    list(APPEND failed "${name}: heap/exception symbols ${hit_text}")
  else()
    message(STATUS "ok: ${name} has no heap or exception symbols")
  endif()
endforeach()

if(firmware_count EQUAL 0)
  message(FATAL_ERROR "no firmware ELF under ${DIR}: build first")
endif()
if(failed)
  list(JOIN failed "\n  " text)
  message(FATAL_ERROR "firmware images must not use the heap or exceptions:\n  ${text}")
endif()
message(STATUS "${firmware_count} firmware ELF(s) checked")
