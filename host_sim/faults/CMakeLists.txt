# Fault injection: HAL and byte-stream wrappers for the in-process
# simulator and HIL, and the fault scenarios' runner. Host code.
add_library(vfsim_faults STATIC
  src/injectors.cpp
  src/scenario.cpp
)
target_include_directories(vfsim_faults PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vfsim_faults PUBLIC vfruntime vfsim_law vf_board_sim PRIVATE vf_warnings)
target_compile_definitions(vfsim_faults PUBLIC
  VFSIM_FAULT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios/faults")

add_executable(vfsim_faults_tool src/main.cpp)
set_target_properties(vfsim_faults_tool PROPERTIES OUTPUT_NAME vfsim_faults)
target_link_libraries(vfsim_faults_tool PRIVATE vfsim_faults vf_warnings)
