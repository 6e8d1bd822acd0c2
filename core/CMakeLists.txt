# The fixture math and the control loop. No heap, no exceptions, no RTTI,
# single-precision float. Depends on Eigen only (and hal/ for the loop binding).
add_library(vfcore STATIC
  src/admittance.cpp
  src/scaling.cpp
  src/path.cpp
  src/closest_point.cpp
  src/fixture.cpp
  src/vision_prediction.cpp
  src/fixture_check.cpp
  src/parameters.cpp
  src/transition.cpp
  src/plane.cpp
  src/tube.cpp
  src/cone.cpp
  src/positioning.cpp
  src/task.cpp
  src/corner_smoothing.cpp
  src/curvature_speed.cpp
  src/progress_monitor.cpp
  src/protocol/crc16.cpp
  src/protocol/cobs.cpp
  src/protocol/frame.cpp
  src/protocol/messages.cpp
  src/protocol/wire_io.cpp
)
target_include_directories(vfcore PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(vfcore PUBLIC Eigen3::Eigen PRIVATE vf_warnings)
target_compile_options(vfcore
  PRIVATE -fno-exceptions -fno-rtti
  # fp-contract=off is PUBLIC: every user of the core headers gets the same
  # unfused arithmetic, so replays are bit-identical on x86-64 and Cortex-M4F.
  PUBLIC -ffp-contract=off)
target_compile_definitions(vfcore PUBLIC
  EIGEN_NO_MALLOC
  # No SIMD and no over-alignment: the same operation order on every target.
  EIGEN_DONT_VECTORIZE
  EIGEN_MAX_STATIC_ALIGN_BYTES=0)

# The controller runtime behind the HAL: sensing, servo, vision
# input, the tick, the host link. Kept apart so that vfcore stays HAL-free.
add_library(vfruntime STATIC
  src/runtime/low_pass.cpp
  src/runtime/sensing.cpp
  src/runtime/servo.cpp
  src/runtime/vision.cpp
  src/runtime/reference_stage.cpp
  src/runtime/fixture_stage.cpp
  src/runtime/controller.cpp
  src/link/wire_requests.cpp
  src/link/task_loader.cpp
  src/link/host_link.cpp
  src/link/runtime.cpp
  src/link/config_image.cpp
  src/safety/faults.cpp
  src/safety/safety_config.cpp
  src/safety/fault_latch.cpp
  src/safety/device_detector.cpp
  src/safety/motion_detector.cpp
  src/safety/vision_detector.cpp
  src/safety/link_detector.cpp
  src/safety/command_gate.cpp
)
target_link_libraries(vfruntime PUBLIC vfcore vfhal PRIVATE vf_warnings)
target_compile_options(vfruntime PRIVATE -fno-exceptions -fno-rtti)

# Packaging: `cmake --install` puts the core's headers, library and
# a CMake package under the prefix; another project then uses
# find_package(vfcore) and links vf::vfcore (docs/examples/consumer).
# vf_warnings is exported only because CMake records a static library's
# private link dependencies; it adds nothing to a consumer's compile flags.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS vfcore vf_warnings EXPORT vfcoreTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/vf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp"
  PATTERN "runtime" EXCLUDE PATTERN "safety" EXCLUDE)
install(EXPORT vfcoreTargets NAMESPACE vf:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vfcore)
configure_package_config_file(cmake/vfcoreConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/vfcoreConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vfcore)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vfcoreConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vfcoreConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/vfcoreConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vfcore)
