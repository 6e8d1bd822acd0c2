# The HIL link's drivers and session (docs/hil.md): shared by every board
# that can run its firmware against a simulated world over a serial port.
add_library(vf_hil STATIC src/devices.cpp src/server.cpp)
target_include_directories(vf_hil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vf_hil PUBLIC vfruntime vfhal vf_board_sim PRIVATE vf_warnings)
target_compile_options(vf_hil PRIVATE -fno-exceptions -fno-rtti)
