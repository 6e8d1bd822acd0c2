# The comparison behind the HIL checks (compare.cmake), as functions that
# work on any two summary.json files, so that each way a comparison can
# fail is pinned on hand-made summaries (test_summary_checks.cmake). Run
# on its own, it compares two given summaries:
#   cmake -DRC_A=0 -DSUMMARY_A=a.json -DRC_B=0 -DSUMMARY_B=b.json
#         -DTARGET=name [-DCHECKS="key<=value;key==value"] -P summary_checks.cmake
#
# The rules:
#  - both runs must have exited 0 (a run that fails, even the same way on
#    both sides, is a failed check, not an equal one);
#  - summary.json must be valid JSON (vfsim writes null for a metric with no
#    data; NaN or Infinity are not JSON and are refused);
#  - every compared key must be present on both sides;
#  - telemetry_sha256 must be 64 hex digits on both sides, never empty or null;
#  - counts and flags (completed, reached_target, exits, faults, fault_bits,
#    frames) must be a number or a boolean, never null;
#  - a measured metric (errors, times) is a number or null; a string such as
#    "NaN" is refused. null means "no data" (time_after_switch_s without a
#    switch): for the equality comparison, null equals only null, so both
#    runs must agree that there is no data; a bound (CHECKS) on a null
#    metric fails, since no data cannot meet a bound.

cmake_policy(VERSION 3.19)  # IN_LIST, string(JSON)

set(VF_SUMMARY_HASH_KEYS telemetry_sha256)
set(VF_SUMMARY_COUNT_KEYS exits faults fault_bits frames)
set(VF_SUMMARY_FLAG_KEYS completed reached_target)
set(VF_SUMMARY_METRIC_KEYS mean_error_px max_error_px true_mean_error_m time_s time_after_switch_s)
set(VF_SUMMARY_KEYS ${VF_SUMMARY_HASH_KEYS} ${VF_SUMMARY_METRIC_KEYS} ${VF_SUMMARY_FLAG_KEYS} ${VF_SUMMARY_COUNT_KEYS})

# vf_summary_read(<file> <prefix>): sets <prefix>_<key> for every key of
# VF_SUMMARY_KEYS (a metric with no data is the string "null"), or fails
# naming the file and the key.
function(vf_summary_read file prefix)
  if(NOT EXISTS "${file}")
    message(FATAL_ERROR "${file} was not written")
  endif()
  file(READ "${file}" json)
  string(JSON ignored ERROR_VARIABLE parse_error LENGTH "${json}")
  if(parse_error)
    message(FATAL_ERROR "${file} is not valid JSON (a NaN or Infinity metric is not JSON): ${parse_error}")
  endif()
  foreach(key IN LISTS VF_SUMMARY_KEYS)
    string(JSON type ERROR_VARIABLE missing TYPE "${json}" ${key})
    if(missing)
      message(FATAL_ERROR "${file}: key ${key} is missing")
    endif()
    string(JSON value GET "${json}" ${key})
    if(key IN_LIST VF_SUMMARY_HASH_KEYS)
      if(NOT type STREQUAL "STRING" OR NOT value MATCHES "^[0-9a-f]+$")
        message(FATAL_ERROR "${file}: ${key} is '${value}' (${type}), not a hash: an empty or null hash proves nothing")
      endif()
      string(LENGTH "${value}" digits)
      if(NOT digits EQUAL 64)
        message(FATAL_ERROR "${file}: ${key} '${value}' has ${digits} hex digits, not 64")
      endif()
    elseif(key IN_LIST VF_SUMMARY_FLAG_KEYS)
      if(NOT type STREQUAL "BOOLEAN")
        message(FATAL_ERROR "${file}: ${key} is '${value}' (${type}), not true or false")
      endif()
    elseif(key IN_LIST VF_SUMMARY_COUNT_KEYS)
      if(NOT type STREQUAL "NUMBER")
        message(FATAL_ERROR "${file}: ${key} is '${value}' (${type}), not a number")
      endif()
    elseif(type STREQUAL "NULL")
      set(value "null")
    elseif(NOT type STREQUAL "NUMBER")
      message(FATAL_ERROR "${file}: ${key} is '${value}' (${type}), not a number or null")
    endif()
    set(${prefix}_${key} "${value}" PARENT_SCOPE)
  endforeach()
endfunction()

# vf_summary_compare(<prefix_a> <prefix_b> <label_a> <label_b>): every key
# equal, null only to null.
function(vf_summary_compare a b label_a label_b)
  foreach(key IN LISTS VF_SUMMARY_KEYS)
    if(NOT "${${a}_${key}}" STREQUAL "${${b}_${key}}")
      message(FATAL_ERROR "${key}: ${label_a} ${${a}_${key}}, ${label_b} ${${b}_${key}}")
    endif()
  endforeach()
endfunction()

# vf_summary_check_bounds(<prefix> <checks>): each of "key<=number" or
# "key==value" holds; a null or non-numeric value fails a bound.
function(vf_summary_check_bounds prefix checks)
  foreach(check IN LISTS checks)
    if(NOT check MATCHES "^([a-z_]+)(<=|==)(.+)$")
      message(FATAL_ERROR "bad check '${check}'")
    endif()
    set(key ${CMAKE_MATCH_1})
    set(op ${CMAKE_MATCH_2})
    set(limit ${CMAKE_MATCH_3})
    if(NOT key IN_LIST VF_SUMMARY_KEYS)
      message(FATAL_ERROR "check '${check}': ${key} is not a compared key (${VF_SUMMARY_KEYS})")
    endif()
    set(value "${${prefix}_${key}}")
    if(value STREQUAL "null")
      message(FATAL_ERROR "${key} is null (no data), so it cannot meet the check ${check}")
    endif()
    if(op STREQUAL "==")
      if(NOT "${value}" STREQUAL "${limit}")
        message(FATAL_ERROR "${key} = ${value}, expected ${limit}")
      endif()
    else()
      set(number "^-?[0-9]+(\\.[0-9]+)?([eE][-+]?[0-9]+)?$")
      if(NOT value MATCHES "${number}" OR NOT limit MATCHES "${number}")
        message(FATAL_ERROR "check '${check}': '${value}' or '${limit}' is not a number")
      endif()
      if(value GREATER limit)
        message(FATAL_ERROR "${key} = ${value}, over the bound ${limit}")
      endif()
    endif()
  endforeach()
endfunction()

# vf_summary_check_exit(<label> <rc>): the run exited 0 (a signal is a
# string such as "Segmentation fault").
function(vf_summary_check_exit label rc)
  if(NOT "${rc}" STREQUAL "0")
    message(FATAL_ERROR "${label} exited '${rc}', not 0: a failed run is not compared")
  endif()
endfunction()

# vf_hil_compare(<rc_a> <summary_a> <rc_b> <summary_b> <target> <checks>):
# the whole HIL check on two finished runs (a: in-process, b: over TARGET).
function(vf_hil_compare rc_a summary_a rc_b summary_b target checks)
  vf_summary_check_exit("vfsim run (in-process)" "${rc_a}")
  vf_summary_check_exit("vfsim hil (over ${target})" "${rc_b}")
  vf_summary_read("${summary_a}" a)
  vf_summary_read("${summary_b}" b)
  vf_summary_compare(a b "in-process" "over ${target}")
  vf_summary_check_bounds(b "${checks}")
  message("${target}: telemetry_sha256 ${b_telemetry_sha256} equals the in-process one; mean error ${b_mean_error_px} px, "
          "time ${b_time_s} s, exits ${b_exits}")
endfunction()

if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  foreach(v RC_A SUMMARY_A RC_B SUMMARY_B TARGET)
    if(NOT DEFINED ${v})
      message(FATAL_ERROR "summary_checks.cmake: -D${v}= is missing")
    endif()
  endforeach()
  vf_hil_compare("${RC_A}" "${SUMMARY_A}" "${RC_B}" "${SUMMARY_B}" "${TARGET}" "${CHECKS}")
endif()
