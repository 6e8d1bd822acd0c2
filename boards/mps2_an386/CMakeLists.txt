# MPS2 AN386 (Cortex-M4F) as QEMU's mps2-an386 models it: the CI target.
# Encoders, force and PWM come over the HIL link; the self-test
# image closes the loop around the sim board's stage instead.
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../cortex_m ${CMAKE_BINARY_DIR}/boards/cortex_m)

find_program(VF_QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)
# Every image runs the same way: semihosting for exit code and text, no
# monitor. CTest runs test images through CMAKE_CROSSCOMPILING_EMULATOR.
set(VF_QEMU_MPS2_AN386
  ${VF_QEMU_SYSTEM_ARM} -M mps2-an386 -nographic -monitor none
  -semihosting-config enable=on,target=native)
set(CMAKE_CROSSCOMPILING_EMULATOR "${VF_QEMU_MPS2_AN386};-kernel" CACHE STRING
  "Runs an mps2_an386 ELF (the ELF path follows -kernel)")
# Deterministic timing for the self-test and the benchmark: one instruction
# per virtual nanosecond (toolchain-notes), and sleep=off so that idle time
# (wfi until the next SysTick) is skipped instead of waited for in real time.
# Not for the unit tests: icount makes QEMU about 1.5x slower.
set(VF_QEMU_MPS2_AN386_ICOUNT ${VF_QEMU_MPS2_AN386} -icount shift=0,sleep=off CACHE INTERNAL "")

vf_define_board(mps2_an386 LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld
  SOURCES board.cpp cmsdk_uart.cpp cmsdk_watchdog.cpp)

add_subdirectory(${PROJECT_SOURCE_DIR}/boards/hil ${CMAKE_BINARY_DIR}/boards/hil)
# The HIL image (docs/hil.md): encoders, force and motors on UART1.
vf_firmware_image(mps2_an386-hil hil_firmware.cpp)
target_link_libraries(mps2_an386-hil PRIVATE vf_hil)
# The HIL checks over QEMU need the host build's vfsim (a host tool this
# cross build does not make): tests/run-all builds the host preset first.
set(VF_HOST_VFSIM ${PROJECT_SOURCE_DIR}/build/host/host_sim/vfsim CACHE FILEPATH
  "vfsim of a host build, for the HIL checks over QEMU")
include(${PROJECT_SOURCE_DIR}/tests/hil/hil_checks.cmake)
vf_hil_checks(hil_qemu qemu $<TARGET_FILE:mps2_an386-hil> ${VF_HOST_VFSIM})

# The self-test closes the loop around the sim board's stage (boards/sim).
vf_firmware_image(mps2_an386-selftest selftest.cpp)
target_link_libraries(mps2_an386-selftest PRIVATE vfruntime vf_board_sim)
# UART0 carries the binary telemetry: to null, so the log shows the verdict.
add_test(NAME mps2_an386_selftest
  COMMAND ${VF_QEMU_MPS2_AN386_ICOUNT} -serial null -kernel $<TARGET_FILE:mps2_an386-selftest>)
set_tests_properties(mps2_an386_selftest PROPERTIES TIMEOUT 60)
