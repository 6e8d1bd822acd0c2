# HIL checks (docs/hil.md): vf_hil_checks(<prefix> <target> <firmware> <vfsim>)
# registers, for the baseline, a tube, a cone and fine positioning, a test
# that the run over the HIL link equals the in-process run bit for bit and
# meets the scenario's bounds, and one that a corrupted HilSensing frame
# faults the firmware and holds the motors. `vfsim` is the host build's.
function(vf_hil_checks prefix target firmware vfsim)
  set(dir ${PROJECT_SOURCE_DIR}/tests/hil)
  set(checks_baseline "completed==ON;faults==0;mean_error_px<=1.0")
  set(checks_tube "completed==ON;faults==0;exits==0")
  set(checks_cone "reached_target==ON;faults==0;exits==0")
  set(checks_fine_positioning "reached_target==ON;faults==0;time_after_switch_s<=2.0")
  foreach(s baseline tube cone fine_positioning)
    add_test(NAME ${prefix}_${s}
      COMMAND ${CMAKE_COMMAND} -DVFSIM=${vfsim} -DTARGET=${target} -DFIRMWARE=${firmware}
              -DSCENARIO=${dir}/${s}.toml -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${prefix}_${s}
              "-DCHECKS=${checks_${s}}" -P ${dir}/compare.cmake)
    set_tests_properties(${prefix}_${s} PROPERTIES TIMEOUT 600)
  endforeach()
  add_test(NAME ${prefix}_corrupted_sensing_frame
    COMMAND ${CMAKE_COMMAND} -DVFSIM=${vfsim} -DTARGET=${target} -DFIRMWARE=${firmware}
            -DSCENARIO=${dir}/corrupted.toml -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${prefix}_corrupted
            -DCORRUPT_TICK=1000 -P ${dir}/compare.cmake)
  set_tests_properties(${prefix}_corrupted_sensing_frame PROPERTIES TIMEOUT 600)
endfunction()
