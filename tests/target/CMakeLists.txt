# On-target tests: the core's CppUTest suites cross-built as *-tests.elf and
# run under the board's emulator through CTest (CMAKE_CROSSCOMPILING_EMULATOR,
# set by the board). Pass/fail is the semihosting exit code. Plus the
# benchmark image (bench/).
#
# Boards without an emulator (a real MCU) build no test images.
if(NOT CMAKE_CROSSCOMPILING_EMULATOR)
  message(STATUS "VF_BOARD=${VF_BOARD} has no emulator: no on-target test images")
  return()
endif()

# CppUTest for the target, cross-built once from Debian's source package.
set(VF_CPPUTEST_ARM_DIR ${PROJECT_SOURCE_DIR}/build/cpputest-arm CACHE PATH
  "Cache dir of the cross-built CppUTest (toolchain/build-cpputest-arm)")
execute_process(
  COMMAND ${PROJECT_SOURCE_DIR}/toolchain/build-cpputest-arm ${VF_CPPUTEST_ARM_DIR}
  RESULT_VARIABLE cpputest_rc)
if(NOT cpputest_rc EQUAL 0)
  message(FATAL_ERROR "toolchain/build-cpputest-arm failed (${cpputest_rc}); see above")
endif()
add_library(vf_cpputest_target STATIC IMPORTED)
set_target_properties(vf_cpputest_target PROPERTIES
  IMPORTED_LOCATION ${VF_CPPUTEST_ARM_DIR}/install/lib/libCppUTest.a
  INTERFACE_INCLUDE_DIRECTORIES ${VF_CPPUTEST_ARM_DIR}/install/include
  INTERFACE_COMPILE_DEFINITIONS "CPPUTEST_MEM_LEAK_DETECTION_DISABLED;CPPUTEST_USE_LONG_LONG")

# tests/support/allocation_counter.cpp works here unchanged: CppUTest's
# allocator hooks stay silent without its leak detector, but on newlib every
# allocation, operator new included, reaches malloc, which --wrap counts.
add_library(vf_target_test_support OBJECT
  cpputest_platform.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
target_include_directories(vf_target_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(vf_target_test_support PUBLIC vfcore vf_board_sim vf_cpputest_target PRIVATE vf_warnings)

# The suites that run on the target: every core suite (no files, no host
# libraries). A suite is listed here once it is registered in
# tests/CMakeLists.txt. Not yet here: test_protocol, which does not compile for
# a 32-bit target (tests/core/test_protocol.cpp converts uint64_t to size_t under
# -Wconversion); its owner is told.
set(VF_TARGET_SUITES
  core/test_admittance
  core/test_closest_point
  core/test_fixture
  core/test_vision_prediction
  runtime/test_vision_compensation_loop
  core/test_plane
  core/test_tube
  core/test_cone
  core/test_positioning
  core/test_task
  core/test_paper_notes
  runtime/test_sensing
  runtime/test_config_image
  runtime/test_servo
  runtime/test_runtime_loop
  runtime/test_pipeline
  safety/test_detectors
  safety/test_safety_loop
  core/test_parameters
)

# Known target-only failures, one test at most per suite, each reported to the
# suite's owner, as VF_TARGET_EXCLUDE_<suite> <test>: none at present. (The
# runtime rig, tests/support/runtime_rig.hpp, keeps its 330 KiB of fake-port
# buffers, path and runtime on the heap: as a local it overflowed the 32 KiB
# stack, which the MPU stack guard now turns into a fault.)

foreach(suite_path IN LISTS VF_TARGET_SUITES)
  get_filename_component(suite ${suite_path} NAME)
  # The runner (target_main.cpp) is compiled per suite: it takes the suite's
  # VF_TARGET_EXCLUDE_TEST below.
  vf_test_image(${suite}-tests ${PROJECT_SOURCE_DIR}/tests/${suite_path}.cpp target_main.cpp)
  target_link_libraries(${suite}-tests PRIVATE vf_target_test_support vfruntime m)
  # Suites that read a file of the source tree (test_protocol reads
  # docs/protocol.md) do so through semihosting, from the host's disk.
  # _GNU_SOURCE: g++ on Linux predefines it, and the suites use POSIX M_PI,
  # which newlib shows only with it.
  target_compile_definitions(${suite}-tests PRIVATE VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" _GNU_SOURCE)
  # No built-in malloc/new semantics: GCC would otherwise delete an unused
  # malloc/free or new/delete pair, and the allocation counter's self-test
  # (test_fixture) would see nothing. (The host build gets the same effect
  # from CppUTest's allocation macros.)
  target_compile_options(${suite}-tests PRIVATE -fno-builtin-malloc -fno-builtin-free -fno-allocation-dce)
  target_link_options(${suite}-tests PRIVATE
    -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
  add_test(NAME target_${suite} COMMAND ${suite}-tests)
  if(DEFINED VF_TARGET_EXCLUDE_${suite})
    message(STATUS "on target, ${suite} leaves out ${VF_TARGET_EXCLUDE_${suite}}")
    target_compile_definitions(${suite}-tests PRIVATE
      VF_TARGET_EXCLUDE_TEST="${VF_TARGET_EXCLUDE_${suite}}")
  endif()
  set_tests_properties(target_${suite} PROPERTIES TIMEOUT 300 LABELS target)
endforeach()

# The benchmark: a firmware-class image (the heap trap is linked) that prints
# `bench <case> insns_per_tick=<N>` under -icount shift=0. It uses the QEMU
# board's simulated plant and SysTick.
if(VF_BOARD STREQUAL "mps2_an386")
  vf_firmware_image(vf-bench bench/bench.cpp)
  target_link_libraries(vf-bench PRIVATE vfruntime vf_board_sim m)
  target_include_directories(vf-bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_test(NAME vf_bench COMMAND ${VF_QEMU_MPS2_AN386_ICOUNT} -kernel $<TARGET_FILE:vf-bench>)
  set_tests_properties(vf_bench PROPERTIES TIMEOUT 300 LABELS target)
endif()

# Packaging: a firmware project uses the core, installed (find_package) or
# as a subdirectory (docs/examples/consumer), cross-built with this toolchain.
foreach(mode install subdir)
  add_test(NAME packaging_${mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DBUILD_DIR=${CMAKE_BINARY_DIR}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/packaging_${mode}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_packaging.cmake)
  set_tests_properties(packaging_${mode} PROPERTIES TIMEOUT 300 RESOURCE_LOCK vf_build_tree)
endforeach()

# A user's CMAKE_CXX_FLAGS on the command line replaces the toolchain's CPU
# flags: the configure must stop and say so (toolchain/check-cpu-flags.cmake).
add_test(NAME toolchain_cpu_flags_refused
  COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} -B ${CMAKE_CURRENT_BINARY_DIR}/cpu_flags_refused
    -DCMAKE_TOOLCHAIN_FILE=${CMAKE_TOOLCHAIN_FILE} -DVF_BOARD=${VF_BOARD} -DCMAKE_CXX_FLAGS=-g)
set_tests_properties(toolchain_cpu_flags_refused PROPERTIES TIMEOUT 120
  PASS_REGULAR_EXPRESSION "CMAKE_CXX_FLAGS is \"-g\": it lacks -mcpu=cortex-m4")

# The stack guard (boards/cortex_m/fault.cpp): a stack overflow on purpose
# must end in a fault recorded as one, with the safe state applied. _guard:
# the MPU's guard region stops a recursion; _limit: the tick's stack-pointer
# check catches one frame that steps over the guard.
if(VF_BOARD STREQUAL "mps2_an386")
  foreach(case guard limit)
    vf_test_image(stack_${case}-tests stack_guard/stack_guard_test.cpp)
    string(TOUPPER ${case} case_upper)
    # VF_STACK_BYTES: the board script's VF_STACK_SIZE (mps2_an386.ld).
    target_compile_definitions(stack_${case}-tests PRIVATE VF_STACK_CASE_${case_upper} VF_STACK_BYTES=32768U)
    add_test(NAME target_stack_${case} COMMAND stack_${case}-tests)
    set_tests_properties(target_stack_${case} PROPERTIES TIMEOUT 60 LABELS target)
  endforeach()
endif()
