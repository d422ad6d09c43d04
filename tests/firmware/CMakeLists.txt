# Firmware tests on simulated hardware (issue 5): the generated firmware and the runtime compiled with
# avr-gcc (ATmega328P, run in libsimavr by a harness) and arm-none-eabi-gcc (Cortex-M3, run under
# qemu-system-arm -M mps2-an385 with semihosting). A test whose tool is missing is reported as
# skipped (return code 77); scripts/install-deps.sh installs all of them, so in CI they all run.
find_program(AVR_GCC avr-gcc)
find_program(AVR_SIZE avr-size)
find_program(ARM_GCC arm-none-eabi-gcc)
find_program(ARM_SIZE arm-none-eabi-size)
find_program(QEMU_ARM qemu-system-arm)
pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)

set(fw_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(fw_out ${CMAKE_CURRENT_BINARY_DIR})
set(cm3_dir ${PROJECT_SOURCE_DIR}/lib/codegen/templates/qemu)  # startup, semihosting, linker script
set(AVR_FLAGS -mmcu=atmega328p -DF_CPU=16000000UL -Os -std=c99 -Wall -Wextra -Werror)
set(CM3_FLAGS -mcpu=cortex-m3 -mthumb -Os -std=c99 -Wall -Wextra -Werror -ffunction-sections -fdata-sections)
set(CM3_LINK -nostartfiles --specs=nano.specs --specs=nosys.specs -T ${cm3_dir}/mps2_an385.ld -Wl,--gc-sections)

# A test that only says why it was skipped.
function(wncs_fw_skip name why)
  add_test(NAME ${name} COMMAND sh -c "echo '${why}: skipped'; exit 77")
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()

# avr_elf(<name> <sources...>): ${fw_out}/<name>.elf
function(avr_elf name)
  add_custom_command(OUTPUT ${fw_out}/${name}.elf
    COMMAND ${AVR_GCC} ${AVR_FLAGS} ${AVR_EXTRA_FLAGS} -o ${fw_out}/${name}.elf ${ARGN}
    DEPENDS ${ARGN} COMMENT "avr-gcc ${name}.elf" VERBATIM)
  add_custom_target(fw_${name} ALL DEPENDS ${fw_out}/${name}.elf)
endfunction()

# cm3_elf(<name> <sources...>): ${fw_out}/<name>.elf, startup and semihosting included.
function(cm3_elf name)
  add_custom_command(OUTPUT ${fw_out}/${name}.elf
    COMMAND ${ARM_GCC} ${CM3_FLAGS} ${CM3_EXTRA_FLAGS} -I${cm3_dir} -o ${fw_out}/${name}.elf
            ${cm3_dir}/startup.c ${ARGN} ${CM3_LINK}
    DEPENDS ${ARGN} ${cm3_dir}/startup.c ${cm3_dir}/semihost.h ${cm3_dir}/mps2_an385.ld
    COMMENT "arm-none-eabi-gcc ${name}.elf" VERBATIM)
  add_custom_target(fw_${name} ALL DEPENDS ${fw_out}/${name}.elf)
endfunction()

set(QEMU_CMD ${QEMU_ARM} -M mps2-an385 -nographic -monitor none -serial none
             -semihosting-config enable=on,target=native -icount shift=10 -kernel)

# --- Step 1: toolchain proof ------------------------------------------------------------------------
if(AVR_GCC AND SIMAVR_FOUND)
  add_library(fw_avrsim STATIC avr_sim.cpp)
  target_link_libraries(fw_avrsim PUBLIC PkgConfig::SIMAVR)
  target_include_directories(fw_avrsim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  avr_elf(avr_proof ${fw_dir}/proof/avr_proof.c)
  add_executable(fw_simavr_proof simavr_proof.cpp)
  target_link_libraries(fw_simavr_proof PRIVATE fw_avrsim)
  add_dependencies(fw_simavr_proof fw_avr_proof)
  add_test(NAME firmware.avr_toolchain_in_simavr COMMAND fw_simavr_proof ${fw_out}/avr_proof.elf)
  set_tests_properties(firmware.avr_toolchain_in_simavr PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "PASS")
else()
  wncs_fw_skip(firmware.avr_toolchain_in_simavr "avr-gcc or libsimavr not found")
endif()

if(ARM_GCC AND QEMU_ARM)
  cm3_elf(cm3_proof ${fw_dir}/proof/cm3_proof.c)
  add_test(NAME firmware.cm3_toolchain_in_qemu COMMAND ${QEMU_CMD} ${fw_out}/cm3_proof.elf)
  set_tests_properties(firmware.cm3_toolchain_in_qemu PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "cm3 ok 40600000")
else()
  wncs_fw_skip(firmware.cm3_toolchain_in_qemu "arm-none-eabi-gcc or qemu-system-arm not found")
endif()
