# QEMU netduinoplus2 USART smoke test. The F446 linker script fits the F405
# (1 MiB flash, 128 KiB SRAM at the same addresses), so the image is an
# ordinary firmware image of this board.
vf_firmware_image(netduinoplus2-usart-smoke usart_smoke.cpp)
set(smoke_in ${CMAKE_CURRENT_SOURCE_DIR}/smoke_input.txt)
add_test(NAME netduinoplus2_usart_smoke
  COMMAND ${CMAKE_COMMAND}
    -DQEMU=${VF_QEMU_SYSTEM_ARM} -DELF=$<TARGET_FILE:netduinoplus2-usart-smoke>
    -DINPUT=${smoke_in}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_smoke.cmake)
set_tests_properties(netduinoplus2_usart_smoke PROPERTIES TIMEOUT 60)
