# CTest hil_summary_checks: the HIL comparison (summary_checks.cmake) on the
# hand-made summaries of summaries/, one child cmake per case. Each case
# names the two summaries, the two exit codes, the bounds, and the message
# the comparison must end with (PASS: it must succeed).
#   cmake -P test_summary_checks.cmake
set(dir ${CMAKE_CURRENT_LIST_DIR}/summaries)
set(bounds "completed==ON,faults==0,mean_error_px<=1.0")
# name | summary a | rc a | summary b | rc b | checks (comma-separated) | expected
set(cases
  "equal runs within bounds|good|0|good|0|${bounds}|PASS"
  "no data on both sides, no bound on it|null_metric|0|null_metric|0|completed==ON|PASS"
  "summary not written|absent|0|good|0|${bounds}|absent.json was not written"
  "a metric missing on one side|good|0|missing_key|0|${bounds}|key max_error_px is missing"
  "a metric missing on both sides|missing_key|0|missing_key|0|${bounds}|key max_error_px is missing"
  "a bound on a null metric|null_metric|0|null_metric|0|${bounds}|mean_error_px is null .no data."
  "null on one side only|good|0|switch_time|0|completed==ON|time_after_switch_s: in-process null, over t 1.25"
  "NaN in the JSON|nan_token|0|nan_token|0|${bounds}|not valid JSON"
  "NaN as a string|nan_string|0|nan_string|0|${bounds}|mean_error_px is 'NaN' .STRING., not a number or null"
  "empty hashes|empty_hash|0|empty_hash|0|${bounds}|telemetry_sha256 is '' .STRING., not a hash"
  "null hashes|null_hash|0|null_hash|0|${bounds}|telemetry_sha256 is '' .NULL., not a hash"
  "truncated hashes|short_hash|0|short_hash|0|${bounds}|has 12 hex digits, not 64"
  "different hashes|good|0|other_hash|0|${bounds}|telemetry_sha256: in-process a20e.*, over t b20e"
  "a null count|null_count|0|null_count|0|${bounds}|faults is '' .NULL., not a number"
  "a bound exceeded|good|0|over_bound|0|${bounds}|mean_error_px: in-process 0.3125, over t 1.5"
  "a bound exceeded on both|over_bound|0|over_bound|0|${bounds}|mean_error_px = 1.5, over the bound 1.0"
  "both runs failed the same way|good|1|good|1|${bounds}|vfsim run .in-process. exited '1', not 0"
  "the HIL run failed|good|0|good|1|${bounds}|vfsim hil .over t. exited '1', not 0"
  "the HIL run crashed|good|0|good|Segmentation fault|${bounds}|exited 'Segmentation fault', not 0"
  "a bad check|good|0|good|0|mean_error_px<1|bad check 'mean_error_px<1'"
  "a check on an unknown key|good|0|good|0|mean_eror_px<=1|mean_eror_px is not a compared key")
set(failed 0)
foreach(case IN LISTS cases)
  string(REPLACE "|" ";" f "${case}")
  list(GET f 0 name)
  list(GET f 1 a)
  list(GET f 2 rc_a)
  list(GET f 3 b)
  list(GET f 4 rc_b)
  list(GET f 5 checks)
  list(GET f 6 expected)
  string(REPLACE "," ";" checks "${checks}")
  execute_process(COMMAND ${CMAKE_COMMAND} "-DRC_A=${rc_a}" -DSUMMARY_A=${dir}/${a}.json "-DRC_B=${rc_b}"
                          -DSUMMARY_B=${dir}/${b}.json -DTARGET=t "-DCHECKS=${checks}"
                          -P ${CMAKE_CURRENT_LIST_DIR}/summary_checks.cmake
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REGEX REPLACE "[ \n]+" " " said "${out}${err}")
  string(REGEX REPLACE "^CMake Error at [^ ]+ \\(message\\): " "" said "${said}")
  string(REGEX REPLACE " Call Stack .*" "" said "${said}")
  if(expected STREQUAL "PASS")
    set(ok FALSE)
    if(rc EQUAL 0 AND said MATCHES "equals the in-process one")
      set(ok TRUE)
    endif()
  else()
    set(ok FALSE)
    if(NOT rc EQUAL 0 AND said MATCHES "${expected}")
      set(ok TRUE)
    endif()
  endif()
  if(ok)
    message("ok   ${name}: ${said}")
  else()
    message("FAIL ${name}: expected ${expected}, got exit ${rc}: ${said}")
    math(EXPR failed "${failed} + 1")
  endif()
endforeach()
list(LENGTH cases total)
if(failed GREATER 0)
  message(FATAL_ERROR "${failed} of ${total} HIL comparison cases went wrong")
endif()
message("all ${total} HIL comparison cases behave")
