# Cortex-M4F flags: the single-precision FPU (fpv4-sp-d16) with the hard-float
# ABI, Thumb-2 only. Set through *_FLAGS_INIT (never CACHE ... FORCE), which
# only create the CMAKE_<LANG>_FLAGS cache entries: a user's
# -DCMAKE_<LANG>_FLAGS=... replaces them, and check-cpu-flags.cmake then stops
# the configure saying so. Flags of a user's own go in
# CMAKE_<LANG>_FLAGS_<CONFIG>, which add to these.
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)

set(VF_CPU_FLAGS "-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb")
# -ffp-contract=off: no fused multiply-add, so results are bit-identical with
# the x86-64 host build (toolchain-notes, "Bit-identical float").
set(VF_CODE_FLAGS "-ffunction-sections -fdata-sections -ffp-contract=off")

set(CMAKE_C_FLAGS_INIT "${VF_CPU_FLAGS} ${VF_CODE_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT
    "${VF_CPU_FLAGS} ${VF_CODE_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics")
set(CMAKE_ASM_FLAGS_INIT "${VF_CPU_FLAGS} -x assembler-with-cpp")
# newlib-nano; the board's linker script and its specs (nosys or rdimon) are
# added per image by the board.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${VF_CPU_FLAGS} --specs=nano.specs -Wl,--gc-sections")
