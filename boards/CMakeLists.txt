# One folder per board: its static driver objects and the wiring that hands them
# to the control loop. CMake picks the board at configure time (VF_BOARD).
# The sim board's memory drivers and plant (boards/sim) are built for every
# board: the simulator, the tests and the on-target self-test and benchmark
# use them.
add_subdirectory(sim)
if(VF_BOARD STREQUAL "host")
  add_subdirectory(host)
elseif(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${VF_BOARD}/CMakeLists.txt)
  add_subdirectory(${VF_BOARD})
else()
  message(FATAL_ERROR "VF_BOARD='${VF_BOARD}' has no folder under boards/")
endif()
