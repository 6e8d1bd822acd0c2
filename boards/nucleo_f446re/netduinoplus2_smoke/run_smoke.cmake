# Runs the smoke image on netduinoplus2 with USART1 on QEMU's stdio and
# checks both directions. The input line is piped in half a second after QEMU
# starts: QEMU's USART drops bytes that arrive before the firmware enables the
# receiver. (QEMU 7.2's file chardev has no input-path.)
file(READ ${INPUT} line)
string(STRIP "${line}" line)
execute_process(
  COMMAND sh -c "sleep 0.5; printf '%s\\n' \"${line}\""
  COMMAND ${QEMU} -M netduinoplus2 -nographic -monitor none
    -semihosting-config enable=on,target=native -serial stdio -kernel ${ELF}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 50)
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
