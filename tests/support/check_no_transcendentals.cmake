# cmake -DNM=<nm> "-DLIBS=<archive>;<archive>..." -P check_no_transcendentals.cmake
# Fails when an archive calls a transcendental libm function: two libms
# (glibc on x86-64, newlib on the Cortex-M4F) need not agree on their last
# bit, and the tick must replay bit-identically on both. sqrt is allowed:
# IEEE-754 rounds it correctly everywhere. The archives are every library
# of ours that the firmware links: vfcore (the fixture math and the
# protocol), vfruntime (the loop, sensing, servo, safety) and vf_hil (the
# HIL devices).
if(NOT DEFINED NM OR NOT DEFINED LIBS)
  message(FATAL_ERROR "check_no_transcendentals.cmake: -DNM= and -DLIBS= are required")
endif()
set(failed "")
foreach(lib IN LISTS LIBS)
  if(NOT EXISTS "${lib}")
    message(FATAL_ERROR "${lib} does not exist")
  endif()
  execute_process(COMMAND ${NM} -u ${lib} OUTPUT_VARIABLE undefined RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} -u ${lib} failed")
  endif()
  string(REGEX MATCHALL "[ \t](sin|cos|tan|exp|exp2|expm1|log|log2|log10|log1p|pow|atan|atan2|acos|asin|sinh|cosh|tanh|cbrt|hypot|sincos)f?\n" hits "${undefined}")
  if(hits)
    string(REGEX REPLACE "[ \t\n]+" " " hits "${hits}")
    list(APPEND failed "${lib} calls transcendental libm functions:${hits}")
  else()
    message(STATUS "${lib}: no transcendental libm calls")
  endif()
endforeach()
if(failed)
  string(REPLACE ";" "\n" failed "${failed}")
  message(FATAL_ERROR "${failed}")
endif()
