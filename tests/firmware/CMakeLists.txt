# Firmware tests on simulated hardware: the generated firmware and the runtime compiled with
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
set(AVR_FLAGS -mmcu=atmega328p -DF_CPU=16000000UL -Os -std=gnu99 -Wall -Wextra -Werror -ffunction-sections -fdata-sections -Wl,--gc-sections)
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
  add_library(fw_avrsim STATIC ${PROJECT_SOURCE_DIR}/lib/firmware/src/avr_sim.cpp)  # the library's wrapper, compiled alone
  target_link_libraries(fw_avrsim PUBLIC PkgConfig::SIMAVR)
  target_include_directories(fw_avrsim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  # simavr_test(<test> <program.c> <harness.cpp> <pass regex>): the AVR program, the host harness that
  # runs it in libsimavr, and a test that passes when the harness prints <pass regex>.
  function(simavr_test test program harness regex)
    get_filename_component(elf ${program} NAME_WE)
    get_filename_component(exe ${harness} NAME_WE)
    avr_elf(${elf} ${program})
    add_executable(fw_run_${exe} ${harness})
    target_link_libraries(fw_run_${exe} PRIVATE fw_avrsim)
    add_dependencies(fw_run_${exe} fw_${elf})
    add_test(NAME ${test} COMMAND fw_run_${exe} ${fw_out}/${elf}.elf)
    set_tests_properties(${test} PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "${regex}")
  endfunction()
  simavr_test(firmware.avr_toolchain_in_simavr ${fw_dir}/proof/avr_proof.c simavr_proof.cpp "PASS")
  # Baseline for docs/benchmarks.md: PID_v1's Compute() arithmetic, cycles per call in simavr.
  simavr_test(firmware.pid_v1_baseline_cycles ${fw_dir}/baseline/pid_v1_compute.c simavr_markers.cpp "calls 500 ")
  # What one float / integer operation costs on the ATmega328P (the unit of the cycle budget).
  simavr_test(firmware.avr_operation_costs ${fw_dir}/baseline/avr_op_costs.c avr_op_costs.cpp "ops 10")
  # avr-libc's float +, -, *, / and int->float conversions against the host's IEEE-754 binary32:
  # the reason the UNO's drives can (and must) equal the host run's bit for bit.
  set(AVR_EXTRA_FLAGS -I${fw_dir}/float_ops)
  simavr_test(firmware.avr_float_ops_equal_ieee754 ${fw_dir}/float_ops/avr_float_ops.c float_ops/float_ops_check.cpp "PASS")
  set(AVR_EXTRA_FLAGS)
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

# --- Steps 3-4: the generated firmware -----------------------------------------------------------------
# Generate every variant with the wncs built here (the built-in paper system), then compile each plain-C
# variant with -Wall -Wextra -Werror (the flags of the generated Makefiles).
set(gen_dir ${fw_out}/generated)
set(fw_variants)
foreach(target uno due)
  foreach(node controller plant relay)
    set(sk ${gen_dir}/${target}/wncs_${node})
    set(stamp ${gen_dir}/${target}_${node}.stamp)
    add_custom_command(OUTPUT ${stamp}
      COMMAND $<TARGET_FILE:wncs> codegen --target ${target} --node ${node} --out ${gen_dir}/${target} --force
      COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
      DEPENDS wncs COMMENT "wncs codegen --target ${target} --node ${node}" VERBATIM)
    list(APPEND fw_variants ${target}_${node})
    set(stamp_${target}_${node} ${stamp})
  endforeach()
endforeach()

# The digital Smith predictor's controller, in its own folders: generated/<target>_dsp/.
foreach(target uno due)
  set(stamp ${gen_dir}/${target}_dsp_controller.stamp)
  add_custom_command(OUTPUT ${stamp}
    COMMAND $<TARGET_FILE:wncs> codegen --target ${target} --predictor dsp --out ${gen_dir}/${target}_dsp --force
    COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
    DEPENDS wncs COMMENT "wncs codegen --target ${target} --predictor dsp" VERBATIM)
  set(stamp_${target}_dsp_controller ${stamp})
endforeach()

# [codegen] log = true: the UNO controller streaming its event log, in generated/uno_log/.
set(stamp_uno_log_controller ${gen_dir}/uno_log_controller.stamp)
add_custom_command(OUTPUT ${stamp_uno_log_controller}
  COMMAND $<TARGET_FILE:wncs> codegen --target uno --config ${fw_dir}/log.toml --out ${gen_dir}/uno_log --force
  COMMAND ${CMAKE_COMMAND} -E touch ${stamp_uno_log_controller}
  DEPENDS wncs ${fw_dir}/log.toml COMMENT "wncs codegen --target uno ([codegen] log = true)" VERBATIM)

# [codegen] ident = "prbs": the UNO plant node running its identification run, in generated/uno_ident/.
set(stamp_uno_ident_plant ${gen_dir}/uno_ident_plant.stamp)
add_custom_command(OUTPUT ${stamp_uno_ident_plant}
  COMMAND $<TARGET_FILE:wncs> codegen --target uno --node plant --config ${fw_dir}/ident.toml --out ${gen_dir}/uno_ident --force
  COMMAND ${CMAKE_COMMAND} -E touch ${stamp_uno_ident_plant}
  DEPENDS wncs ${fw_dir}/ident.toml COMMENT "wncs codegen --target uno --node plant ([codegen] ident)" VERBATIM)

# A user's plant (examples/heater-plant-node.toml: drive 0..100 %, an analog sensor): the UNO and DUE plant nodes in
# generated/<target>_heater/, and the DUE's DAC variant (heater_due_dac.toml) in generated/due_dac/.
foreach(target uno due)
  set(stamp_${target}_heater_plant ${gen_dir}/${target}_heater_plant.stamp)
  add_custom_command(OUTPUT ${stamp_${target}_heater_plant}
    COMMAND $<TARGET_FILE:wncs> codegen --target ${target} --node plant --config ${PROJECT_SOURCE_DIR}/examples/heater-plant-node.toml
            --out ${gen_dir}/${target}_heater --force
    COMMAND ${CMAKE_COMMAND} -E touch ${stamp_${target}_heater_plant}
    DEPENDS wncs ${PROJECT_SOURCE_DIR}/examples/heater-plant-node.toml COMMENT "wncs codegen --target ${target} --node plant (heater)" VERBATIM)
endforeach()
set(stamp_due_dac_plant ${gen_dir}/due_dac_plant.stamp)
add_custom_command(OUTPUT ${stamp_due_dac_plant}
  COMMAND $<TARGET_FILE:wncs> codegen --target due --node plant --config ${fw_dir}/heater_due_dac.toml
          --out ${gen_dir}/due_dac --force
  COMMAND ${CMAKE_COMMAND} -E touch ${stamp_due_dac_plant}
  DEPENDS wncs ${fw_dir}/heater_due_dac.toml COMMENT "wncs codegen --target due --node plant (DAC)" VERBATIM)

# plain_elf(<target> <node> [<variant>]): ${fw_out}/<target>[_<variant>]_<node>.elf from generated/<target>[_<variant>]/.
function(plain_elf target node)
  set(tv ${target})
  if(ARGC GREATER 2)
    set(tv ${target}_${ARGV2})
  endif()
  set(sk ${gen_dir}/${tv}/wncs_${node})
  set(elf ${fw_out}/${tv}_${node}.elf)
  set(srcs ${sk}/plain/main.c ${sk}/plain/wncs_board_${target}.c ${sk}/wncs_node.c ${sk}/wncs_protocol.c)
  if(node STREQUAL "controller")
    list(APPEND srcs ${sk}/src/runtime/controller.c ${sk}/src/runtime/estimator.c)
  elseif(tv STREQUAL "uno_ident")
    list(APPEND srcs ${sk}/src/runtime/ident.c)  # the identification drive (lib/runtime ident.c)
  endif()
  if(target STREQUAL "uno")
    set(cmd ${AVR_GCC} ${AVR_FLAGS} -I${sk} -I${sk}/src/runtime -o ${elf} ${srcs} -lm)
  else()
    set(cmd ${ARM_GCC} ${CM3_FLAGS} -I${sk} -I${sk}/src/runtime -o ${elf} ${sk}/plain/startup_due.c ${srcs}
            -nostartfiles --specs=nano.specs --specs=nosys.specs -T ${sk}/plain/sam3x8e.ld -Wl,--gc-sections -lm)
  endif()
  add_custom_command(OUTPUT ${elf} COMMAND ${cmd} DEPENDS ${stamp_${tv}_${node}}
                     COMMENT "compile generated ${tv} ${node} (-Werror)" VERBATIM)
  add_custom_target(fw_gen_${tv}_${node} ALL DEPENDS ${elf})
endfunction()

if(AVR_GCC)
  foreach(node controller plant relay)
    plain_elf(uno ${node})
  endforeach()
  plain_elf(uno controller dsp)
  plain_elf(uno plant heater)
endif()
if(ARM_GCC)
  foreach(node controller plant relay)
    plain_elf(due ${node})
  endforeach()
  plain_elf(due controller dsp)
  plain_elf(due plant heater)
  plain_elf(due plant dac)
endif()

# Every variant compiled warning-free: a test that checks the ELFs exist and reports their sizes.
if(AVR_GCC AND ARM_GCC AND AVR_SIZE AND ARM_SIZE)
  set(all_elves)
  foreach(v ${fw_variants})
    list(APPEND all_elves ${fw_out}/${v}.elf)
  endforeach()
  add_test(NAME firmware.every_variant_compiles_with_Werror
           COMMAND sh -c "${AVR_SIZE} ${fw_out}/uno_controller.elf ${fw_out}/uno_plant.elf ${fw_out}/uno_relay.elf ${fw_out}/uno_dsp_controller.elf ${fw_out}/uno_heater_plant.elf && ${ARM_SIZE} ${fw_out}/due_controller.elf ${fw_out}/due_plant.elf ${fw_out}/due_relay.elf ${fw_out}/due_dsp_controller.elf ${fw_out}/due_heater_plant.elf ${fw_out}/due_dac_plant.elf")
else()
  wncs_fw_skip(firmware.every_variant_compiles_with_Werror "avr-gcc or arm-none-eabi-gcc not found")
endif()
# The runtime also builds in strict ISO C99 on the AVR (no __flash there: the configuration is then
# ordinary const data, see WNCS_RT_ROM), for toolchains or IDEs that do not use GNU C.
if(AVR_GCC)
  set(sk ${gen_dir}/uno/wncs_controller)
  set(strict ${AVR_GCC} -mmcu=atmega328p -Os -std=c99 -pedantic -Wall -Wextra -Werror -I${sk}/src/runtime -c)
  string(REPLACE ";" " " strict "${strict}")
  add_test(NAME firmware.uno_runtime_compiles_as_strict_c99
           COMMAND sh -c "${strict} ${sk}/src/runtime/controller.c -o /dev/null && ${strict} ${sk}/src/runtime/estimator.c -o /dev/null")
  set(sk ${gen_dir}/uno_dsp/wncs_controller)
  set(strict ${AVR_GCC} -mmcu=atmega328p -Os -std=c99 -pedantic -Wall -Wextra -Werror -I${sk}/src/runtime -c)
  string(REPLACE ";" " " strict "${strict}")
  add_test(NAME firmware.uno_dsp_runtime_compiles_as_strict_c99
           COMMAND sh -c "${strict} ${sk}/src/runtime/controller.c -o /dev/null && ${strict} ${sk}/src/runtime/estimator.c -o /dev/null")
endif()

# Clocks and counters over days: the UNO controller of generated/<gen>/ compiled with the test-only starts of its ms
# clock and drive seq (-DWNCS_TEST_CLOCK_START_MS, -DWNCS_TEST_DRIVE_SEQ_START; the user's image has neither, its
# clock starts at 0): ${fw_out}/uno_wrap_<name>.elf.
function(uno_wrap_elf name gen clock_ms drive_seq)
  set(sk ${gen_dir}/${gen}/wncs_controller)
  set(elf ${fw_out}/uno_wrap_${name}.elf)
  set(srcs ${sk}/plain/main.c ${sk}/plain/wncs_board_uno.c ${sk}/wncs_node.c ${sk}/wncs_protocol.c
           ${sk}/src/runtime/controller.c ${sk}/src/runtime/estimator.c)
  add_custom_command(OUTPUT ${elf}
    COMMAND ${AVR_GCC} ${AVR_FLAGS} -DWNCS_TEST_CLOCK_START_MS=${clock_ms}u -DWNCS_TEST_DRIVE_SEQ_START=${drive_seq}u
            -I${sk} -I${sk}/src/runtime -o ${elf} ${srcs} -lm
    DEPENDS ${stamp_${gen}_controller} COMMENT "compile generated ${gen} controller, clock from ${clock_ms} ms" VERBATIM)
  add_custom_target(fw_uno_wrap_${name} ALL DEPENDS ${elf})
endfunction()
# The starts (as tests/firmware_wrap_test.cpp on the host): 3 s into the 6 s run the us stamps (ms x 1000 in 32 bits)
# wrap, 71.6 min of clock, or the ms clock itself, 49.7 days (ms and us stamps together); 2 s in the drive seq
# (0xFFFF skipped), 1.5 s in the plant node's speed seq.
set(wrap_us_ms 4291967)      # 4294967 - 3000: the us stamps pass 2^32 at ms 4294968
set(wrap_ms_ms 4294964296)   # 2^32 - 3000
set(wrap_drive_seq 65435)    # 65535 - 100: 100 drives, ~2 s of fig12's feedback
set(wrap_speed_seq 65460)    # 65535 - 75: 75 speed frames, 1.5 s

# The UNO controller in simavr, closed loop with the network and motor, against the host runtime.
if(AVR_GCC AND SIMAVR_FOUND)
  add_executable(fw_hil_closed_loop hil_closed_loop.cpp)
  target_link_libraries(fw_hil_closed_loop PRIVATE wncs_firmware wncs_codegen wncs_sim wncs_core)
  target_include_directories(fw_hil_closed_loop PRIVATE ${PROJECT_SOURCE_DIR}/lib/firmware/harness)  # the test harness
  add_dependencies(fw_hil_closed_loop fw_gen_uno_controller)
  add_test(NAME firmware.uno_controller_closed_loop_equals_host
           COMMAND fw_hil_closed_loop ${fw_out}/uno_controller.elf 4 0 0 0 1)
  add_test(NAME firmware.uno_controller_survives_corrupt_dropped_duplicated_frames
           COMMAND fw_hil_closed_loop ${fw_out}/uno_controller.elf 4 0.1 0.1 0.1 7)
  # The digital Smith predictor's firmware (the whole fig12 run of 20 s, as in `codegen --report`).
  add_dependencies(fw_hil_closed_loop fw_gen_uno_dsp_controller)
  add_test(NAME firmware.uno_dsp_controller_closed_loop_equals_host
           COMMAND fw_hil_closed_loop ${fw_out}/uno_dsp_controller.elf 20 0 0 0 1 dsp)
  add_test(NAME firmware.uno_dsp_controller_survives_corrupt_dropped_duplicated_frames
           COMMAND fw_hil_closed_loop ${fw_out}/uno_dsp_controller.elf 4 0.1 0.1 0.1 7 dsp)
  # [codegen] log = true: the firmware's streamed log, through a pty into wncs capture, replays through
  # wncs estimate to the t_m the firmware computed (tests/firmware/log_capture.cpp).
  plain_elf(uno controller log)
  add_executable(fw_log_capture log_capture.cpp)
  target_link_libraries(fw_log_capture PRIVATE wncs_test_support wncs_firmware wncs_codegen wncs_capture wncs_sim wncs_core)
  target_include_directories(fw_log_capture PRIVATE ${PROJECT_SOURCE_DIR}/lib/firmware/harness)
  add_dependencies(fw_log_capture fw_gen_uno_log_controller wncs)
  add_dependencies(fw_hil_closed_loop fw_gen_uno_log_controller)
  add_test(NAME firmware.uno_log_controller_closed_loop_equals_host
           COMMAND fw_hil_closed_loop ${fw_out}/uno_log_controller.elf 4 0 0 0 1)
  add_test(NAME firmware.uno_log_streams_through_capture_to_estimate
           COMMAND fw_log_capture ${fw_out}/uno_log_controller.elf $<TARGET_FILE:wncs> ${fw_out} 4)
  # [codegen] ident: the plant node's identification run in simavr against a simulated motor and encoder, its
  # UART bridged live to a pseudo-terminal that `wncs capture` reads; `wncs sysid fit` on the captured CSV
  # recovers the motor (tests/firmware/ident_capture.cpp).
  plain_elf(uno plant ident)
  add_executable(fw_ident_capture ident_capture.cpp)
  target_link_libraries(fw_ident_capture PRIVATE wncs_test_support wncs_firmware wncs_codegen wncs_capture wncs_core
                        nlohmann_json::nlohmann_json)
  target_include_directories(fw_ident_capture PRIVATE ${PROJECT_SOURCE_DIR}/lib/firmware/harness)
  add_dependencies(fw_ident_capture fw_gen_uno_ident_plant wncs)
  add_test(NAME firmware.uno_plant_ident_live_through_pty_capture_to_sysid
           COMMAND fw_ident_capture ${fw_out}/uno_ident_plant.elf $<TARGET_FILE:wncs> ${fw_out} ${fw_dir}/ident.toml
                   ${PROJECT_SOURCE_DIR}/examples/ident-run.csv)
  set_tests_properties(firmware.uno_plant_ident_live_through_pty_capture_to_sysid PROPERTIES TIMEOUT 170
                       PASS_REGULAR_EXPRESSION "PASS")
  set(sk ${gen_dir}/uno_ident/wncs_plant)
  set(strict ${AVR_GCC} -mmcu=atmega328p -Os -std=c99 -pedantic -Wall -Wextra -Werror -I${sk}/src/runtime -c)
  string(REPLACE ";" " " strict "${strict}")
  add_test(NAME firmware.uno_ident_runtime_compiles_as_strict_c99
           COMMAND sh -c "${strict} ${sk}/src/runtime/ident.c -o /dev/null")
  # The plant node's fail-safe on a silent link and its watchdog (tests/firmware/failsafe_plant.cpp); the timeout
  # is the generated one (wncs_config.h), the hang address avr-libc's endless loop in the image.
  find_program(AVR_NM avr-nm)
  add_executable(fw_failsafe_plant failsafe_plant.cpp)
  target_link_libraries(fw_failsafe_plant PRIVATE fw_avrsim wncs_capture)
  add_dependencies(fw_failsafe_plant fw_gen_uno_plant)
  # A user's plant's I/O (tests/firmware/plant_io.cpp): [drive_min, drive_max] onto the PWM's full range, an analog
  # reading onto the plant's output, on the heater's generated UNO plant node.
  add_executable(fw_plant_io plant_io.cpp)
  target_link_libraries(fw_plant_io PRIVATE fw_avrsim wncs_capture)
  add_dependencies(fw_plant_io fw_gen_uno_heater_plant)
  add_test(NAME firmware.uno_plant_maps_drive_range_to_full_pwm_and_analog_input_to_output
           COMMAND fw_plant_io ${fw_out}/uno_heater_plant.elf)
  set_tests_properties(firmware.uno_plant_maps_drive_range_to_full_pwm_and_analog_input_to_output PROPERTIES
                       TIMEOUT 60 PASS_REGULAR_EXPRESSION "PASS")
  set(sk ${gen_dir}/uno/wncs_plant)
  add_test(NAME firmware.uno_plant_failsafe_on_link_loss_and_watchdog
           COMMAND sh ${fw_dir}/failsafe_plant.sh $<TARGET_FILE:fw_failsafe_plant> ${fw_out}/uno_plant.elf
                   ${sk}/wncs_config.h ${AVR_NM})
  set_tests_properties(firmware.uno_plant_failsafe_on_link_loss_and_watchdog PROPERTIES TIMEOUT 60
                       PASS_REGULAR_EXPRESSION "PASS")
  # Every clock and counter started just before its wrap, with loss, duplicates, corruption and reordering (fig12's
  # delays) across it: the drives equal the host run's started there, which equal (with t_m after every tick) the
  # host run's started at 0.
  uno_wrap_elf(dsp_us uno_dsp ${wrap_us_ms} ${wrap_drive_seq})
  uno_wrap_elf(asp_ms uno ${wrap_ms_ms} ${wrap_drive_seq})
  add_dependencies(fw_hil_closed_loop fw_uno_wrap_dsp_us fw_uno_wrap_asp_ms)
  add_test(NAME firmware.uno_dsp_controller_across_us_stamp_and_seq_wraps_equals_host
           COMMAND fw_hil_closed_loop ${fw_out}/uno_wrap_dsp_us.elf 6 0.1 0.1 0.05 11 dsp
                   ${wrap_us_ms} ${wrap_drive_seq} ${wrap_speed_seq})
  add_test(NAME firmware.uno_controller_across_ms_clock_and_seq_wraps_equals_host
           COMMAND fw_hil_closed_loop ${fw_out}/uno_wrap_asp_ms.elf 6 0.1 0.1 0.05 11 asp
                   ${wrap_ms_ms} ${wrap_drive_seq} ${wrap_speed_seq})
  set_tests_properties(firmware.uno_dsp_controller_across_us_stamp_and_seq_wraps_equals_host
                       firmware.uno_controller_across_ms_clock_and_seq_wraps_equals_host
                       PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "PASS")
  set_tests_properties(firmware.uno_controller_closed_loop_equals_host
                       firmware.uno_controller_survives_corrupt_dropped_duplicated_frames
                       firmware.uno_dsp_controller_closed_loop_equals_host
                       firmware.uno_dsp_controller_survives_corrupt_dropped_duplicated_frames
                       PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "PASS")
else()
  wncs_fw_skip(firmware.uno_controller_closed_loop_equals_host "avr-gcc or libsimavr not found")
endif()

# The runtime on Cortex-M3 under qemu replays the host run bit for bit.
if(ARM_GCC AND QEMU_ARM)
  add_executable(fw_qemu_replay qemu_replay.cpp)
  target_link_libraries(fw_qemu_replay PRIVATE wncs_firmware wncs_codegen wncs_sim wncs_core)
  target_include_directories(fw_qemu_replay PRIVATE ${PROJECT_SOURCE_DIR}/lib/firmware/harness)  # the test harness
  add_test(NAME firmware.cm3_runtime_in_qemu_equals_host COMMAND fw_qemu_replay ${fw_out}/qemu_work 6)
  add_test(NAME firmware.cm3_dsp_runtime_in_qemu_equals_host COMMAND fw_qemu_replay ${fw_out}/qemu_work_dsp 6 dsp)
  # The wraps (as on the UNO): the host run started just before them, with frame faults, replayed from there.
  add_test(NAME firmware.cm3_dsp_runtime_in_qemu_across_us_stamp_and_seq_wraps_equals_host
           COMMAND fw_qemu_replay ${fw_out}/qemu_work_wrap_us 6 dsp ${wrap_us_ms} ${wrap_drive_seq} ${wrap_speed_seq}
                   0.1 0.1 0.05 11)
  add_test(NAME firmware.cm3_runtime_in_qemu_across_ms_clock_and_seq_wraps_equals_host
           COMMAND fw_qemu_replay ${fw_out}/qemu_work_wrap_ms 6 asp ${wrap_ms_ms} ${wrap_drive_seq} ${wrap_speed_seq}
                   0.1 0.1 0.05 11)
  set_tests_properties(firmware.cm3_runtime_in_qemu_equals_host firmware.cm3_dsp_runtime_in_qemu_equals_host
                       firmware.cm3_dsp_runtime_in_qemu_across_us_stamp_and_seq_wraps_equals_host
                       firmware.cm3_runtime_in_qemu_across_ms_clock_and_seq_wraps_equals_host
                       PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "PASS")
else()
  wncs_fw_skip(firmware.cm3_runtime_in_qemu_equals_host "arm-none-eabi-gcc or qemu-system-arm not found")
endif()

# sketch_tests(<target> <script> <test suffix> <pass regex> <nodes...>): one test per node that builds the
# generated sketch folder of <target> with <script> SKETCH_DIR OUT_DIR (exit 77: tool missing, skipped).
function(sketch_tests target script suffix regex)
  foreach(node ${ARGN})
    set(t firmware.${target}_${node}_sketch_${suffix})
    add_test(NAME ${t} COMMAND sh ${script} ${gen_dir}/${target}/wncs_${node} ${fw_out}/${target}_sketch_${node})
    set_tests_properties(${t} PROPERTIES TIMEOUT 170 SKIP_RETURN_CODE 77 PASS_REGULAR_EXPRESSION "${regex}")
  endforeach()
endfunction()

# The UNO sketches (.ino + C files) through Debian's Arduino core with arduino-mk; the sketch's files
# with -Werror (needs -DDECIMAL_DIG=__DECIMAL_DIG__ on Debian 12).
if(AVR_GCC AND EXISTS /usr/share/arduino/Arduino.mk)
  sketch_tests(uno ${fw_dir}/arduino_mk_sketch.sh builds_with_arduino_mk "built with the Arduino core: OK" controller plant)
  add_test(NAME firmware.uno_ident_plant_sketch_builds_with_arduino_mk
           COMMAND sh ${fw_dir}/arduino_mk_sketch.sh ${gen_dir}/uno_ident/wncs_plant ${fw_out}/uno_sketch_ident_plant)
  set_tests_properties(firmware.uno_ident_plant_sketch_builds_with_arduino_mk PROPERTIES TIMEOUT 170 SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "built with the Arduino core: OK")
  add_test(NAME firmware.uno_dsp_controller_sketch_builds_with_arduino_mk
           COMMAND sh ${fw_dir}/arduino_mk_sketch.sh ${gen_dir}/uno_dsp/wncs_controller ${fw_out}/uno_sketch_dsp_controller)
  set_tests_properties(firmware.uno_dsp_controller_sketch_builds_with_arduino_mk PROPERTIES TIMEOUT 170 SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "built with the Arduino core: OK")
  # A user's plant (examples/heater-plant-node.toml: analogRead for the sensor, analogWrite of the mapped drive).
  add_test(NAME firmware.uno_heater_plant_sketch_builds_with_arduino_mk
           COMMAND sh ${fw_dir}/arduino_mk_sketch.sh ${gen_dir}/uno_heater/wncs_plant ${fw_out}/uno_sketch_heater_plant)
  set_tests_properties(firmware.uno_heater_plant_sketch_builds_with_arduino_mk PROPERTIES TIMEOUT 170
                       SKIP_RETURN_CODE 77 PASS_REGULAR_EXPRESSION "built with the Arduino core: OK")
else()
  wncs_fw_skip(firmware.uno_controller_sketch_builds_with_arduino_mk "avr-gcc or arduino-mk not found")
endif()

# The DUE sketches (.ino as C++, .c as GNU C11, Cortex-M3) against a stub of the Arduino SAM core's API
# (due_sketch/Arduino.h; the core itself is not packaged in Debian), with -Werror, linked.
if(ARM_GCC)
  sketch_tests(due ${fw_dir}/due_sketch/build_due_sketch.sh builds_against_sam_api "against the SAM core API stub: OK"
               controller plant relay)
  add_test(NAME firmware.due_dsp_controller_sketch_builds_against_sam_api
           COMMAND sh ${fw_dir}/due_sketch/build_due_sketch.sh ${gen_dir}/due_dsp/wncs_controller ${fw_out}/due_dsp_sketch_controller)
  set_tests_properties(firmware.due_dsp_controller_sketch_builds_against_sam_api PROPERTIES TIMEOUT 170 SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "against the SAM core API stub: OK")
  # A user's plant on the DUE: 12-bit PWM or the DAC, analogRead of the sensor.
  foreach(tv due_heater due_dac)
    add_test(NAME firmware.${tv}_plant_sketch_builds_against_sam_api
             COMMAND sh ${fw_dir}/due_sketch/build_due_sketch.sh ${gen_dir}/${tv}/wncs_plant ${fw_out}/${tv}_sketch_plant)
    set_tests_properties(firmware.${tv}_plant_sketch_builds_against_sam_api PROPERTIES TIMEOUT 170
                         SKIP_RETURN_CODE 77 PASS_REGULAR_EXPRESSION "against the SAM core API stub: OK")
  endforeach()
  # The DUE folder's own Makefile, as a user runs it: `make` in a copy of the generated folder builds the plain/ image
  # (.elf and the .bin bossac flashes), as `make` in the UNO's builds its .hex; the heater's plant node (DAC-free PWM
  # at 12 bits, analog sensor) too.
  foreach(v due:controller due_heater:plant)
    string(REPLACE ":" ";" vn ${v})
    list(GET vn 0 tv)
    list(GET vn 1 node)
    set(t firmware.${tv}_${node}_folder_builds_with_make)
    add_test(NAME ${t}
             COMMAND sh -c "rm -rf \"$2\" && cp -r \"$1\" \"$2\" && make -s -C \"$2\" && test -s \"$2/plain/wncs_${node}.bin\" && echo 'make: OK'"
                     sh ${gen_dir}/${tv}/wncs_${node} ${fw_out}/${tv}_make_${node})
    set_tests_properties(${t} PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "make: OK")
  endforeach()
else()
  wncs_fw_skip(firmware.due_controller_sketch_builds_against_sam_api "arm-none-eabi-gcc not found")
endif()
