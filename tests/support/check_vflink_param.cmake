# vflink param with a bad NAME=VALUE: exit 2, a message naming it, nothing sent
# (the device does not exist, so any attempt to open it would say so).
foreach(bad "c_tau=abc" "c_tau=" "c_tau=1e39" "c_tau=0.3abc" "c_tau=7" "nosuch=1")
  execute_process(COMMAND ${VFLINK} param unix:/nonexistent/vf.sock ${bad}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 2)
    message(FATAL_ERROR "vflink param ${bad}: exit ${rc}, expected 2 (${err})")
  endif()
  if(NOT err MATCHES "vflink param: ")
    message(FATAL_ERROR "vflink param ${bad}: no message (${err})")
  endif()
  if(err MATCHES "nonexistent")
    message(FATAL_ERROR "vflink param ${bad}: tried to open the link (${err})")
  endif()
  message(STATUS "vflink param ${bad}: ${err}")
endforeach()
