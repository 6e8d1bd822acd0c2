# The camera's frames and the image tracker (docs/vftrack.md): a renderer of
# the printed path as a camera sees it, and an XVision-style local line
# tracker. OpenCV from Debian (toolchain/install-deps host): core, imgproc,
# imgcodecs and videoio only. Debian ships no CMake package for these
# -dev packages alone, so the headers and libraries are found directly.
find_path(VF_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(vf_opencv_modules core imgproc imgcodecs videoio)
set(vf_opencv_libraries)
foreach(module IN LISTS vf_opencv_modules)
  find_library(VF_OPENCV_${module} opencv_${module})
  if(NOT VF_OPENCV_${module})
    message(FATAL_ERROR "OpenCV's ${module} module is missing: run toolchain/install-deps host "
                        "(libopencv-imgproc-dev, libopencv-imgcodecs-dev, libopencv-videoio-dev)")
  endif()
  list(APPEND vf_opencv_libraries ${VF_OPENCV_${module}})
endforeach()
if(NOT VF_OPENCV_INCLUDE_DIR)
  message(FATAL_ERROR "OpenCV's headers are missing: run toolchain/install-deps host")
endif()
add_library(vf_opencv INTERFACE)
target_include_directories(vf_opencv SYSTEM INTERFACE ${VF_OPENCV_INCLUDE_DIR})
target_link_libraries(vf_opencv INTERFACE ${vf_opencv_libraries})

add_library(vfvision STATIC
  src/render.cpp
  src/line_tracker.cpp
  src/overlay.cpp
  src/calibrate.cpp
)
target_include_directories(vfvision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# vfcore brings the project's Eigen configuration (no SIMD, no over-alignment)
# and -ffp-contract=off: the vision types are shared with the world and the
# tests, which are built with it.
target_link_libraries(vfvision PUBLIC vf_opencv vfcore PRIVATE vf_warnings)

# The tracker's time per frame (docs/benchmarks.md); a command, not a test.
add_executable(vfvision_bench src/bench_vision_main.cpp)
target_link_libraries(vfvision_bench PRIVATE vfvision CLI11::CLI11 vf_cli vf_warnings)
