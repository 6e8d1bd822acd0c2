# vflink: the host library and CLI for the vfcore link protocol.
# The protocol itself is vf/protocol (one implementation, shared with the
# firmware); the link drivers (tty, pty, sockets) are the host board's.
if(NOT TARGET vfboard_host)
  message(STATUS "vflink: not built (it needs the host board's link drivers, VF_BOARD=host)")
  return()
endif()
add_library(vflink_lib STATIC link.cpp)
target_include_directories(vflink_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vflink_lib PUBLIC vfcore vfruntime vfboard_host PRIVATE vf_warnings)

add_executable(vflink main.cpp)
target_link_libraries(vflink PRIVATE vflink_lib vflink_input CLI11::CLI11 vf_cli vf_warnings)

# Host ns per full runtime tick (a benchmark, not a test).
add_executable(vfbench_runtime bench_runtime.cpp)
target_link_libraries(vfbench_runtime PRIVATE vfruntime vf_board_sim CLI11::CLI11 vf_cli vf_warnings)
