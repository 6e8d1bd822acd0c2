# The simulated world of host_sim: robot, force sensor, camera and
# tracker, operator, scenarios and the lock-step runner. Host code, double
# precision: the world is physics, not firmware.
add_library(vfsim_world STATIC
  src/random.cpp
  src/curve.cpp
  src/guided_path.cpp
  src/path_driver.cpp
  src/robot.cpp
  src/force_sensor.cpp
  src/camera.cpp
  src/image_camera.cpp
  src/cameras_command.cpp
  src/human_operator.cpp
  src/controller.cpp
  src/runtime_controller.cpp
  src/child_process.cpp
  src/hil.cpp
  src/scenario.cpp
  src/runner.cpp
  src/tracker_process.cpp
  src/stats.cpp
  src/sha256.cpp
  src/outputs.cpp
  src/progress.cpp
  src/run_command.cpp
  src/paper_command.cpp
  src/calibration.cpp
  src/compare_command.cpp
  src/stress_command.cpp
)
target_include_directories(vfsim_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# vfsim_law brings the strict TOML reader (host_sim/src/toml_reader.hpp).
target_link_libraries(vfsim_world PUBLIC vfcore vfruntime vfvision vfsim_law vfboard_host vf_board_sim
  tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json PkgConfig::NETTLE PRIVATE Boost::headers vf_warnings)
target_compile_definitions(vfsim_world PRIVATE
  VFSIM_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/host_sim/plots/plot_run.py"
  VFSIM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")

# Simulated seconds per wall second of the Table I study (docs/benchmarks.md).
add_executable(vfsim_world_bench src/bench_world_main.cpp)
target_link_libraries(vfsim_world_bench PRIVATE vfsim_world CLI11::CLI11 vf_cli vf_warnings)

# The same run/paper commands as a stand-alone tool.
add_executable(vfsim_world_tool src/world_run_main.cpp)
set_target_properties(vfsim_world_tool PROPERTIES OUTPUT_NAME vfsim_world)
target_link_libraries(vfsim_world_tool PRIVATE vfsim_world CLI11::CLI11 vf_cli vf_warnings)
