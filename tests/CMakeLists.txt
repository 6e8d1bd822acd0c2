# CppUTest suites, one executable per suite, each registered with CTest.
# Cross builds use the target's CppUTest and emulator instead (tests/target).
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(target)
  return()
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)

add_library(vf_test_support OBJECT support/test_main.cpp support/allocation_counter.cpp)
target_include_directories(vf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vf_test_support PUBLIC vfcore vf_board_sim PkgConfig::CPPUTEST PRIVATE vf_warnings)
# Count direct calls to the C allocator from our own objects too.
target_link_options(vf_test_support INTERFACE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)

# vf_add_suite(<name> <sources...>): a CppUTest executable and its CTest entry.
function(vf_add_suite name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE vf_test_support vf_warnings)
  add_test(NAME ${name} COMMAND ${name} -c)
endfunction()

vf_add_suite(test_admittance core/test_admittance.cpp)
vf_add_suite(test_closest_point core/test_closest_point.cpp)
vf_add_suite(test_fixture core/test_fixture.cpp)
vf_add_suite(test_vision_prediction core/test_vision_prediction.cpp)

# vfsim law, through the library the tool is built from.
if(TARGET vfsim_law)
  vf_add_suite(test_law_cli host_sim/test_law_cli.cpp)
  target_link_libraries(test_law_cli PRIVATE vfsim_law)
  target_compile_definitions(test_law_cli PRIVATE
    VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  # vfsim field, the same way.
  vf_add_suite(test_field_cli host_sim/test_field_cli.cpp)
  target_link_libraries(test_field_cli PRIVATE vfsim_law)
  target_compile_definitions(test_field_cli PRIVATE
    VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()

# The runtime behind the HAL and the protocol.
vf_add_suite(test_protocol core/test_protocol.cpp)
target_compile_definitions(test_protocol PRIVATE VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vf_add_suite(test_sensing runtime/test_sensing.cpp)
target_link_libraries(test_sensing PRIVATE vfruntime)
vf_add_suite(test_servo runtime/test_servo.cpp)
target_link_libraries(test_servo PRIVATE vfruntime)

# Plane, tube, cone, positioning and task fixtures.
vf_add_suite(test_plane core/test_plane.cpp)
vf_add_suite(test_tube core/test_tube.cpp)
vf_add_suite(test_cone core/test_cone.cpp)
vf_add_suite(test_positioning core/test_positioning.cpp)
vf_add_suite(test_task core/test_task.cpp)
vf_add_suite(test_guidance_corners core/test_guidance_corners.cpp)
vf_add_suite(test_paper_notes core/test_paper_notes.cpp)
if(TARGET vfsim_law)
  vf_add_suite(test_law_fixtures host_sim/test_law_fixtures.cpp)
  target_link_libraries(test_law_fixtures PRIVATE vfsim_law)
  target_compile_definitions(test_law_fixtures PRIVATE
    VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()
vf_add_suite(test_config_image runtime/test_config_image.cpp)
target_link_libraries(test_config_image PRIVATE vfruntime)
vf_add_suite(test_runtime_loop runtime/test_runtime_loop.cpp)
target_link_libraries(test_runtime_loop PRIVATE vfruntime)
vf_add_suite(test_pipeline runtime/test_pipeline.cpp)
target_link_libraries(test_pipeline PRIVATE vfruntime)
vf_add_suite(test_vision_compensation_loop runtime/test_vision_compensation_loop.cpp)
target_link_libraries(test_vision_compensation_loop PRIVATE vfruntime)

# The simulated world of host_sim.
if(TARGET vfsim_world)
  foreach(suite test_world_models test_world_runner test_world_scenario test_host_outputs)
    vf_add_suite(${suite} host_sim/${suite}.cpp)
    target_link_libraries(${suite} PRIVATE vfsim_world)
    target_compile_definitions(${suite} PRIVATE
      VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  endforeach()
endif()
if(TARGET vfsim_world)
  # The parameter table through the fixture-file and scenario readers.
  vf_add_suite(test_parameters_toml host_sim/test_parameters_toml.cpp)
  target_link_libraries(test_parameters_toml PRIVATE vfsim_world)
  target_compile_definitions(test_parameters_toml PRIVATE
    VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()
# Usage errors exit 2 in every host tool with a command line.
if(TARGET vfsim AND TARGET vflink AND TARGET vftrack AND TARGET vf_firmware_host)
  add_test(NAME cli_usage_errors_exit_2
    COMMAND ${CMAKE_COMMAND}
      "-DTOOLS=$<TARGET_FILE:vfsim>;$<TARGET_FILE:vfbench>;$<TARGET_FILE:vflink>;$<TARGET_FILE:vftrack>;$<TARGET_FILE:vfsim_world_tool>;$<TARGET_FILE:vfsim_world_bench>;$<TARGET_FILE:vfbench_runtime>;$<TARGET_FILE:vf_firmware_host>"
      -DVFSIM=$<TARGET_FILE:vfsim> -DFIXTURE=${PROJECT_SOURCE_DIR}/host_sim/examples/none.toml
      -DTMP=${CMAKE_CURRENT_BINARY_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_usage_exit_code.cmake)
endif()
# vfsim stress: the case generator, the invariants and the replay files;
# then 200 random tasks in the closed loop within 2 minutes, failing on any
# failure (docs/stress.md).
if(TARGET vfsim_world AND TARGET vfsim)
  vf_add_suite(test_stress host_sim/test_stress.cpp)
  target_link_libraries(test_stress PRIVATE vfsim_world)
  target_compile_definitions(test_stress PRIVATE
    VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_test(NAME vfsim_stress_200
    COMMAND vfsim stress --count 200 --seed 1 --max-failures 0 --out ${CMAKE_CURRENT_BINARY_DIR}/stress_200)
  set_tests_properties(vfsim_stress_200 PROPERTIES TIMEOUT 120)
  # The world off the task plane: 3-D curve, points and helix, the helix runs.
  vf_add_suite(test_world_3d host_sim/test_world_3d.cpp)
  target_link_libraries(test_world_3d PRIVATE vfsim_world)
  target_compile_definitions(test_world_3d PRIVATE
    VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()
# vfsim run and vfsim paper as commands; Ctrl-C on the vfsim executable.
if(TARGET vfsim_world AND TARGET vfsim)
  vf_add_suite(test_run_command host_sim/test_run_command.cpp)
  target_link_libraries(test_run_command PRIVATE vfsim_world)
  add_dependencies(test_run_command vfsim)
  target_compile_definitions(test_run_command PRIVATE VFSIM_EXE="$<TARGET_FILE:vfsim>"
    VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()
if(TARGET vflink_lib)
  vf_add_suite(test_vflink host_sim/test_vflink.cpp)
  target_link_libraries(test_vflink PRIVATE vflink_lib vflink_input)
  vf_add_suite(test_vflink_param host_sim/test_vflink_param.cpp)
  target_link_libraries(test_vflink_param PRIVATE vflink_input)
endif()
if(TARGET vflink)
  # test_vflink also runs the vflink executable on bad input.
  target_compile_definitions(test_vflink PRIVATE VFLINK_EXE="$<TARGET_FILE:vflink>")
  add_dependencies(test_vflink vflink)
  # `vflink param` refuses a bad assignment with exit 2 before it opens the link.
  add_test(NAME vflink_param_usage_errors
    COMMAND ${CMAKE_COMMAND} -DVFLINK=$<TARGET_FILE:vflink>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_vflink_param.cmake)
endif()

# Safety supervision: supervisor, loop, injectors and fault scenarios.
vf_add_suite(test_detectors safety/test_detectors.cpp)
target_link_libraries(test_detectors PRIVATE vfruntime)
vf_add_suite(test_safety_loop safety/test_safety_loop.cpp)
target_link_libraries(test_safety_loop PRIVATE vfruntime)
if(TARGET vfsim_faults)
  vf_add_suite(test_safety_injection safety/test_safety_injection.cpp)
  target_link_libraries(test_safety_injection PRIVATE vfsim_faults)
  target_compile_definitions(test_safety_injection PRIVATE VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()
# libFuzzer harnesses of the protocol decoders (clang): tests/fuzz/run-short.
option(VF_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
if(VF_FUZZ)
  add_subdirectory(fuzz)
endif()
# Every library of ours the firmware links: vfcore, vfruntime, vf_hil.
set(firmware_libraries $<TARGET_FILE:vfcore> $<TARGET_FILE:vfruntime>)
if(TARGET vf_hil)
  list(APPEND firmware_libraries $<TARGET_FILE:vf_hil>)
endif()
add_test(NAME core_no_transcendentals
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DLIBS=${firmware_libraries}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_no_transcendentals.cmake)
# The folders of core/ are layers: none includes one above it, and no wire
# type is seen below the host link.
add_test(NAME core_layers
  COMMAND ${CMAKE_COMMAND} -DCORE=${PROJECT_SOURCE_DIR}/core -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_core_layers.cmake)
# Every loop of core/ has a compile-time bound: a constant in its condition or
# a `// bound:` comment naming one.
add_test(NAME core_loop_bounds
  COMMAND ${CMAKE_COMMAND} -DCORE=${PROJECT_SOURCE_DIR}/core -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_loop_bounds.cmake)
vf_add_suite(test_vision runtime/test_vision.cpp)
target_link_libraries(test_vision PRIVATE vfruntime)
vf_add_suite(test_task_upload runtime/test_task_upload.cpp)
target_link_libraries(test_task_upload PRIVATE vfruntime)
# The parameter table and every entry point of the core that checks through it.
vf_add_suite(test_parameters core/test_parameters.cpp)
target_link_libraries(test_parameters PRIVATE vfruntime)

# HIL: the firmware's host build as a separate process over ptys
# must give the in-process telemetry bit for bit (tests/hil). QEMU's run of
# the same checks is registered by the mps2_an386 board.
# The comparison of the HIL checks on hand-made summaries: each way it must
# fail (missing, null or NaN metric, empty hash, failed runs) is pinned.
add_test(NAME hil_summary_checks
  COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/hil/test_summary_checks.cmake)
if(TARGET vfsim AND TARGET vf_firmware_host)
  include(${CMAKE_CURRENT_SOURCE_DIR}/hil/hil_checks.cmake)
  vf_hil_checks(hil_host_process host-process $<TARGET_FILE:vf_firmware_host> $<TARGET_FILE:vfsim>)
  # The tracker stub as a third process, feeding the firmware's host link.
  add_test(NAME hil_host_process_baseline_vftrack
    COMMAND ${CMAKE_COMMAND} -DVFSIM=$<TARGET_FILE:vfsim> -DTARGET=host-process
            -DFIRMWARE=$<TARGET_FILE:vf_firmware_host> -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/hil/baseline.toml
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/hil_host_process_baseline_vftrack "-DHIL_ARGS=--tracker;process"
            "-DCHECKS=completed==ON;faults==0" -P ${CMAKE_CURRENT_SOURCE_DIR}/hil/compare.cmake)
endif()
vf_add_suite(test_sim_board boards/test_sim_board.cpp)
target_link_libraries(test_sim_board PRIVATE vf_board_sim)
if(TARGET vf_hil)
  vf_add_suite(test_hil_server boards/test_hil_server.cpp)
  target_link_libraries(test_hil_server PRIVATE vf_hil)
endif()
# Passivity as a property: seeded random tasks, parameters and measurements
# through the Controller (tests/support/passivity_cases.hpp).
vf_add_suite(test_passivity core/test_passivity.cpp)
target_link_libraries(test_passivity PRIVATE vfruntime)
# The image tracker against the renderer's ground truth (host_sim/vision).
if(TARGET vfvision)
  vf_add_suite(test_image_tracker host_sim/test_image_tracker.cpp)
  target_link_libraries(test_image_tracker PRIVATE vfvision)
endif()
# The image camera in the world (camera = "image").
if(TARGET vfsim_world)
  vf_add_suite(test_image_camera host_sim/test_image_camera.cpp)
  target_link_libraries(test_image_camera PRIVATE vfsim_world)
  target_compile_definitions(test_image_camera PRIVATE VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()
