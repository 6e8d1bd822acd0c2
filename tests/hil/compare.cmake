# One HIL check (tests/hil/CMakeLists.txt): the scenario in-process
# (vfsim run) and over the HIL link (vfsim hil --target TARGET) must give the
# same telemetry byte stream (telemetry_sha256) and the same metrics, and
# the metrics must meet the scenario's bounds.
#   cmake -DVFSIM=... -DTARGET=qemu|host-process -DFIRMWARE=... -DSCENARIO=...
#         -DOUT=... [-DCHECKS="key<=value;key==value"] [-DCORRUPT_TICK=k]
#         [-DHIL_ARGS="--tracker;process"] -P compare.cmake
# With CORRUPT_TICK, one HilSensing frame is corrupted instead, and the
# firmware must latch the encoder and force timeouts (fault bits 0 and 2)
# and never drive the motors again.
foreach(v VFSIM TARGET FIRMWARE SCENARIO OUT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "compare.cmake: -D${v}= is missing")
  endif()
endforeach()
if(NOT EXISTS "${VFSIM}")
  message(FATAL_ERROR "${VFSIM} does not exist: build the host preset first (tests/run-all does)")
endif()
if(NOT EXISTS "${FIRMWARE}")
  message(FATAL_ERROR "${FIRMWARE} does not exist: build the firmware first")
endif()
file(REMOVE_RECURSE "${OUT}")

include(${CMAKE_CURRENT_LIST_DIR}/summary_checks.cmake)

if(DEFINED CORRUPT_TICK)
  execute_process(COMMAND "${VFSIM}" hil "${SCENARIO}" --target ${TARGET} --firmware "${FIRMWARE}"
                          --out "${OUT}/hil" --no-plots --timeout 0.5 --inject-corrupt-sensing ${CORRUPT_TICK}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  # The held run does not complete its task, so vfsim exits 1; anything
  # else (0, a usage error, a signal) means the run did not go as it must.
  if(NOT "${rc}" STREQUAL "1")
    message(FATAL_ERROR "vfsim hil with a corrupted frame exited '${rc}', not 1 (the task held, not completed)")
  endif()
  vf_summary_read("${OUT}/hil/summary.json" h)
  math(EXPR both "${h_fault_bits} & 5")
  if(NOT both EQUAL 5)
    message(FATAL_ERROR "a corrupted HilSensing frame latched fault bits ${h_fault_bits}, not the encoder (1) and force (4) timeouts")
  endif()
  # trace.csv: t_s is column 4 (after condition, subject, trial), duty_x and duty_y columns 17 and 18.
  file(STRINGS "${OUT}/hil/trace.csv" rows)
  math(EXPR tick_count "0")
  set(after 0)
  foreach(row IN LISTS rows)
    string(REPLACE "," ";" cells "${row}")
    list(GET cells 3 t)
    if(t MATCHES "^[0-9.]+$")
      math(EXPR tick_count "${tick_count} + 1")
      if(tick_count GREATER ${CORRUPT_TICK})
        list(GET cells 16 dx)
        list(GET cells 17 dy)
        if(NOT dx EQUAL 0 OR NOT dy EQUAL 0)
          message(FATAL_ERROR "the motors were driven at t = ${t} s after the corrupted frame (duty ${dx}, ${dy})")
        endif()
        math(EXPR after "${after} + 1")
      endif()
    endif()
  endforeach()
  if(after LESS 100)
    message(FATAL_ERROR "only ${after} ticks after the corrupted frame: the run should have continued, held")
  endif()
  message("corrupted HilSensing at tick ${CORRUPT_TICK}: fault bits ${h_fault_bits}, ${after} ticks held after it")
  return()
endif()

execute_process(COMMAND "${VFSIM}" run "${SCENARIO}" --out "${OUT}/in_process" --no-plots
                RESULT_VARIABLE rc_a OUTPUT_VARIABLE out_a ERROR_VARIABLE err_a)
message("${out_a}${err_a}")
execute_process(COMMAND "${VFSIM}" hil "${SCENARIO}" --target ${TARGET} --firmware "${FIRMWARE}" --out "${OUT}/hil"
                        --no-plots ${HIL_ARGS}
                RESULT_VARIABLE rc_b OUTPUT_VARIABLE out_b ERROR_VARIABLE err_b)
message("${out_b}${err_b}")
vf_hil_compare("${rc_a}" "${OUT}/in_process/summary.json" "${rc_b}" "${OUT}/hil/summary.json" ${TARGET} "${CHECKS}")
