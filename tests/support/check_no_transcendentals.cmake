# cmake -DNM=<nm> -DLIB=<archive> -P check_no_transcendentals.cmake
# Fails when the archive calls a transcendental libm function: two libms
# (glibc on x86-64, newlib on the Cortex-M4F) need not agree on their last
# bit, and the tick must replay bit-identically on both. sqrt is allowed:
# IEEE-754 rounds it correctly everywhere.
execute_process(COMMAND ${NM} -u ${LIB} OUTPUT_VARIABLE undefined RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} -u ${LIB} failed")
endif()
string(REGEX MATCHALL "[ \t](sin|cos|tan|exp|exp2|expm1|log|log2|log10|log1p|pow|atan|atan2|acos|asin|sinh|cosh|tanh|cbrt|hypot|sincos)f?\n" hits "${undefined}")
if(hits)
  message(FATAL_ERROR "${LIB} calls transcendental libm functions:${hits}")
endif()
message(STATUS "${LIB}: no transcendental libm calls")
