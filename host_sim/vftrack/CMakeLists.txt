# vftrack: the tracker stub. Sends TrackerMeasurement frames over a
# serial device (the host board's link drivers, through vflink's library),
# computed by the world's camera model from a path and the tool position the
# controller reports in its Telemetry, or replayed from a CSV log
# (docs/vftrack.md).
if(NOT TARGET vflink_lib)
  message(STATUS "vftrack: not built (it needs vflink's library and the host board)")
  return()
endif()
add_executable(vftrack main.cpp)
target_link_libraries(vftrack PRIVATE vflink_lib vflink_input vftrack_input vfsim_world CLI11::CLI11 vf_cli vf_warnings)
# The same program with image I/O (cameras, videos, image files, --record):
# OpenCV's videoio and imgcodecs load about 220 shared libraries at start-up,
# so vftrack itself links neither and runs vftrack-images, next to it, for a
# command line that needs them (docs/vftrack.md, "Images").
add_executable(vftrack_images main.cpp frames.cpp)
set_target_properties(vftrack_images PROPERTIES OUTPUT_NAME vftrack-images)
target_compile_definitions(vftrack_images PRIVATE VFTRACK_IMAGE_IO)
target_link_libraries(vftrack_images PRIVATE vflink_lib vflink_input vftrack_input vfsim_world CLI11::CLI11 vf_cli vf_warnings)
add_dependencies(vftrack vftrack_images)

# End to end over a pty: tests/host_sim/test_vftrack.cpp runs the vftrack executable.
# Registered here, not in tests/, because it needs the executable's target.
if(VF_BUILD_TESTS)
  add_executable(test_vftrack ${PROJECT_SOURCE_DIR}/tests/host_sim/test_vftrack.cpp)
  target_link_libraries(test_vftrack PRIVATE vf_test_support vflink_lib vf_warnings)
  target_compile_definitions(test_vftrack PRIVATE VFTRACK_EXE="$<TARGET_FILE:vftrack>")
  add_dependencies(test_vftrack vftrack)
  add_test(NAME test_vftrack COMMAND test_vftrack -c)
  set_tests_properties(test_vftrack PROPERTIES TIMEOUT 20)
endif()

# vfsim run --tracker process against the in-process run (tests/host_sim/test_tracker_process.cpp).
if(VF_BUILD_TESTS)
  add_executable(test_tracker_process ${PROJECT_SOURCE_DIR}/tests/host_sim/test_tracker_process.cpp)
  target_link_libraries(test_tracker_process PRIVATE vf_test_support vfsim_world vf_warnings)
  target_compile_definitions(test_tracker_process PRIVATE VFTRACK_EXE="$<TARGET_FILE:vftrack>"
                             VF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_tracker_process vftrack)
  add_test(NAME test_tracker_process COMMAND test_tracker_process -c)
  set_tests_properties(test_tracker_process PROPERTIES TIMEOUT 120)
endif()

# vftrack with images, recordings and calibration (tests/host_sim/test_vftrack_images.cpp).
if(VF_BUILD_TESTS)
  add_executable(test_vftrack_images ${PROJECT_SOURCE_DIR}/tests/host_sim/test_vftrack_images.cpp)
  target_link_libraries(test_vftrack_images PRIVATE vfvision vf_test_support vf_warnings)
  target_compile_definitions(test_vftrack_images PRIVATE VFTRACK_EXE="$<TARGET_FILE:vftrack>"
                             VF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_dependencies(test_vftrack_images vftrack vftrack_images)
  add_test(NAME test_vftrack_images COMMAND test_vftrack_images -c)
  set_tests_properties(test_vftrack_images PROPERTIES TIMEOUT 60)
endif()
