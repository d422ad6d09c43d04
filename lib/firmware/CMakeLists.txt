# lib/firmware: the generated firmware built and run (toolchain runs, flash/RAM sizes, cycles per control
# step): `wncs codegen --report`. With libsimavr (Debian libsimavr-dev) it runs the UNO firmware in closed
# loop; qemu-system-arm replays the runtime on a Cortex-M3. The closed-loop harness (harness/hil.hpp) is
# for the firmware tests and this library, not a public API.
# The frame protocol (lib/codegen/templates/wncs_protocol.c) comes compiled with wncs_codegen.
add_library(wncs_firmware src/report.cpp src/measure.cpp src/hil.cpp src/qemu.cpp src/plant_run.cpp)
target_include_directories(wncs_firmware PUBLIC include
                           PRIVATE harness ${PROJECT_SOURCE_DIR}/lib/codegen/templates)
target_link_libraries(wncs_firmware PUBLIC wncs_codegen wncs_design wncs_core
                      PRIVATE wncs_sim wncs_runtime_adaptor wncs_runtime wncs_discretize fmt::fmt
                              nlohmann_json::nlohmann_json)
pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)
if(SIMAVR_FOUND)
  target_sources(wncs_firmware PRIVATE src/avr_sim.cpp)
  target_compile_definitions(wncs_firmware PRIVATE WNCS_HAVE_SIMAVR=1)
  target_link_libraries(wncs_firmware PRIVATE PkgConfig::SIMAVR)
endif()
