# The sim board (docs/porting.md, "The sim board"): memory HAL drivers and the
# simulated plant. Portable (HAL only, no heap), so host tools and the
# firmware images link the same library.
if(NOT TARGET vf_board_sim)
  add_library(vf_board_sim STATIC src/memory_drivers.cpp src/plant.cpp src/stage.cpp src/board.cpp)
  target_include_directories(vf_board_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(vf_board_sim PUBLIC vfhal PRIVATE vf_warnings)
  # No exceptions in any build. RTTI only on the host: its users there (the
  # world, the tests) take the drivers' type information (UBSan's vptr
  # check); the firmware toolchain turns RTTI off for everything.
  target_compile_options(vf_board_sim PRIVATE -fno-exceptions)
endif()
