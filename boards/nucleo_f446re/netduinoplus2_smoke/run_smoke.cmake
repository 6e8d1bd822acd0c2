# Runs the smoke image on netduinoplus2 with USART1 on QEMU's stdio and
# checks both directions. The input line, marked with '>', is piped in every
# 0.2 s for 3 s: QEMU's USART drops bytes that arrive before the firmware
# enables the receiver, and QEMU may start late on a loaded machine. (QEMU
# 7.2's file chardev has no input-path.)
file(READ ${INPUT} line)
string(STRIP "${line}" line)
execute_process(
  COMMAND sh -c "for i in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15; do sleep 0.2; printf '>%s\\n' \"${line}\"; done"
  COMMAND ${QEMU} -M netduinoplus2 -nographic -monitor none
    -semihosting-config enable=on,target=native -serial stdio -kernel ${ELF}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 40)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "smoke image failed (exit ${rc})")
endif()
if(NOT out MATCHES "vfcore usart smoke: tx ok")
  message(FATAL_ERROR "TX: the greeting did not reach the serial port")
endif()
if(NOT out MATCHES "echo: ${line}")
  message(FATAL_ERROR "RX: the input line was not echoed")
endif()
