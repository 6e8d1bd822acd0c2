# The host board: POSIX drivers (serial link over a pty, socket or tty; the
# monotonic clock), the sim board's eq. (16) stage as its built-in robot, and
# its Board (src/board.cpp). vflink uses the same link drivers.
add_library(vfboard_host STATIC
  src/posix_serial_port.cpp
  src/link_device.cpp
  src/host_clock.cpp
  src/board.cpp
  src/hil_mode.cpp
)
target_include_directories(vfboard_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../hil ${CMAKE_BINARY_DIR}/boards/hil)
target_link_libraries(vfboard_host PUBLIC vfruntime vf_hil vf_board_sim PRIVATE vf_warnings)

if(NOT CMAKE_CROSSCOMPILING)
  find_package(CLI11 REQUIRED)
  add_executable(vf_firmware_host src/main.cpp)
  target_link_libraries(vf_firmware_host PRIVATE vfboard_host CLI11::CLI11 vf_cli vf_warnings)
endif()
