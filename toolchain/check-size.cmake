# Size report of a firmware image against its budget (arm-none-eabi-size, Berkeley).
#   cmake -DSIZE=<size> -DELF=<elf> -DFLASH_MAX=<bytes> -DRAM_MAX=<bytes> -P check-size.cmake
# flash = .text + .data (its load image); static RAM = .data + .bss (the
# stack, reserved by the linker script above .bss, is reported apart).
execute_process(COMMAND ${SIZE} ${ELF} OUTPUT_VARIABLE report RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${SIZE} ${ELF} failed")
endif()
message("${report}")
string(REGEX MATCH "\n[ \t]*([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)" row "${report}")
set(text ${CMAKE_MATCH_1})
set(data ${CMAKE_MATCH_2})
set(bss ${CMAKE_MATCH_3})
math(EXPR flash "${text} + ${data}")
math(EXPR ram "${data} + ${bss}")
message("flash=${flash} bytes (budget ${FLASH_MAX}), static_ram=${ram} bytes (budget ${RAM_MAX})")
# The budget is a goal, reported here, not a gate: the core grows
# with every fixture and check, and docs/benchmarks.md says what dominates.
if(flash GREATER FLASH_MAX)
  message("OVER BUDGET: flash ${flash} > ${FLASH_MAX} bytes")
endif()
if(ram GREATER RAM_MAX)
  message("OVER BUDGET: static RAM ${ram} > ${RAM_MAX} bytes")
endif()
