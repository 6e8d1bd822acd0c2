# The GNU Arm Embedded compiler and binutils (Debian's gcc-arm-none-eabi), and
# nothing else: CPU flags live in a separate file per core (cortex-m4f.cmake),
# as PX4 separates Toolchain-arm-none-eabi from its Platform/*-cortex-m4 file.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(VF_ARM_PREFIX arm-none-eabi-)
set(CMAKE_C_COMPILER ${VF_ARM_PREFIX}gcc)
set(CMAKE_CXX_COMPILER ${VF_ARM_PREFIX}g++)
set(CMAKE_ASM_COMPILER ${VF_ARM_PREFIX}gcc)
find_program(CMAKE_AR ${VF_ARM_PREFIX}ar REQUIRED)
find_program(CMAKE_RANLIB ${VF_ARM_PREFIX}ranlib REQUIRED)
find_program(CMAKE_OBJCOPY ${VF_ARM_PREFIX}objcopy REQUIRED)
find_program(CMAKE_OBJDUMP ${VF_ARM_PREFIX}objdump REQUIRED)
find_program(CMAKE_NM ${VF_ARM_PREFIX}nm REQUIRED)
find_program(CMAKE_SIZE ${VF_ARM_PREFIX}size REQUIRED)

# Bare metal has no loader to link a test executable for: try-compile a
# static library instead.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Programs (emulators, size tools) come from the host; header-only packages
# such as Eigen are found on the host too, since they carry no binaries.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
