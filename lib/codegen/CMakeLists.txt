# lib/codegen: emits the firmware of the testbed (controller, plant and relay nodes for the UNO and the
# DUE). The runtime's C sources (lib/runtime) and the board templates (templates/) are embedded in the
# library at build time, so `wncs codegen` works from any directory with nothing else installed.
# With libsimavr (Debian libsimavr-dev) the library can also run the UNO firmware in closed loop
# (hil.hpp) for `wncs codegen --report` and the firmware tests.
file(GLOB codegen_runtime_files CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/lib/runtime/src/*.c ${PROJECT_SOURCE_DIR}/lib/runtime/include/wncs/runtime/*.h)
file(GLOB_RECURSE codegen_template_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/templates/*)
set(codegen_inc ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_sources.inc)
add_custom_command(
  OUTPUT ${codegen_inc}
  COMMAND ${CMAKE_COMMAND} -DOUT=${codegen_inc} -DRUNTIME_DIR=${PROJECT_SOURCE_DIR}/lib/runtime
          -DTEMPLATE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/templates -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_sources.cmake
  DEPENDS ${codegen_runtime_files} ${codegen_template_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_sources.cmake
  COMMENT "Embedding the runtime sources and the board templates into wncs_codegen")
# The frame protocol is compiled for the host too: the closed-loop harness speaks it to the firmware.
add_library(wncs_codegen src/codegen.cpp src/files.cpp src/report.cpp src/measure.cpp src/hil.cpp src/qemu.cpp
                         templates/wncs_protocol.c ${codegen_inc})
target_include_directories(wncs_codegen PUBLIC include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR}/templates)
target_link_libraries(wncs_codegen PUBLIC wncs_core wncs_design wncs_runtime_adaptor wncs_sim wncs_runtime
                      PRIVATE wncs_discretize wncs_approx fmt::fmt nlohmann_json::nlohmann_json)
pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)
if(SIMAVR_FOUND)
  target_sources(wncs_codegen PRIVATE src/avr_sim.cpp)
  target_compile_definitions(wncs_codegen PRIVATE WNCS_HAVE_SIMAVR=1)
  target_link_libraries(wncs_codegen PRIVATE PkgConfig::SIMAVR)
endif()
