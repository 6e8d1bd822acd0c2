# Packaging check: another project uses the cross-built core
#   MODE=install:   `cmake --install` this build into a scratch prefix, then
#                   configure and build docs/examples/consumer with find_package;
#   MODE=subdir:    configure and build the consumer with add_subdirectory.
# Both with the same toolchain file as this build.
#   cmake -DMODE=... -DBUILD_DIR=... -DSOURCE_DIR=... -DTOOLCHAIN=... -DWORK=... -P check_packaging.cmake
file(REMOVE_RECURSE ${WORK})
set(consumer ${SOURCE_DIR}/docs/examples/consumer)
if(MODE STREQUAL "install")
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK}/prefix
    RESULT_VARIABLE rc OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install failed")
  endif()
  if(NOT EXISTS ${WORK}/prefix/lib/cmake/vfcore/vfcoreConfig.cmake)
    message(FATAL_ERROR "no vfcoreConfig.cmake under the prefix")
  endif()
  set(how -DCMAKE_PREFIX_PATH=${WORK}/prefix)
  set(build_type Release)
else()
  set(how -DVFCORE_SOURCE_DIR=${SOURCE_DIR})
  # The core is compiled again here: without optimisation, to keep CI short
  # (what is checked is that the build works, not its speed).
  set(build_type Debug)
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${consumer} -B ${WORK}/consumer
    -DCMAKE_TOOLCHAIN_FILE=${TOOLCHAIN} -DCMAKE_BUILD_TYPE=${build_type} ${how}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer configure failed:\n${out}\n${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/consumer --target consumer -j 2
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer build failed:\n${out}\n${err}")
endif()
message(STATUS "consumer built with ${MODE}")
