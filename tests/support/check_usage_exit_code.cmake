# Every host tool exits 2 on a usage error, with CLI11's message, and 0 for
# --help (host_sim/cli/include/vf/cli_parse.hpp). vfsim's numeric options
# refuse non-finite and single-precision-overflowing numbers the same way.
#   cmake -DTOOLS="a;b;..." -DVFSIM=... -DFIXTURE=... -DTMP=... -P check_usage_exit_code.cmake
function(expect code stderr_part)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 30)
  if(NOT rc STREQUAL "${code}")
    message(FATAL_ERROR "${ARGN}: exit ${rc}, expected ${code}\n${out}${err}")
  endif()
  if(NOT stderr_part STREQUAL "" AND NOT err MATCHES "${stderr_part}")
    message(FATAL_ERROR "${ARGN}: stderr lacks \"${stderr_part}\":\n${err}")
  endif()
  message("ok (exit ${rc}): ${ARGN}")
endfunction()

foreach(tool IN LISTS TOOLS)
  expect(2 "--no-such-option|is required" ${tool} --no-such-option)
  expect(0 "" ${tool} --help)
endforeach()

expect(2 "A subcommand is required" ${VFSIM})
expect(2 "--threads" ${VFSIM} run x.toml --out ${TMP}/usage --threads abc)
foreach(bad nan inf -inf 1e39 1x)
  expect(2 "--push" ${VFSIM} field ${FIXTURE} --out ${TMP}/usage.csv --push ${bad} 0 0)
  expect(2 "--box" ${VFSIM} field ${FIXTURE} --out ${TMP}/usage.csv --box -1 1 -1 ${bad})
  expect(2 "--z" ${VFSIM} field ${FIXTURE} --out ${TMP}/usage.csv --z ${bad})
  expect(2 "--timeout" ${VFSIM} hil x.toml --out ${TMP}/usage --timeout ${bad})
endforeach()
if(EXISTS ${TMP}/usage.csv OR EXISTS ${TMP}/usage)
  message(FATAL_ERROR "a refused command line wrote ${TMP}/usage*")
endif()
