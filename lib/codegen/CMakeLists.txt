# lib/codegen: emits the firmware of the testbed (controller, plant and relay nodes for the UNO and the
# DUE): sources and files only. The runtime's C sources (lib/runtime) and the board templates (templates/)
# are embedded in the library at build time, so `wncs codegen` works from any directory with nothing else
# installed. Building, measuring and running the firmware on simulated hardware is lib/firmware.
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
# The frame protocol is compiled for the host too: lib/firmware's closed-loop harness and the tests speak it.
add_library(wncs_codegen src/codegen.cpp src/files.cpp src/fail_safe.cpp templates/wncs_protocol.c ${codegen_inc})
target_include_directories(wncs_codegen PUBLIC include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR}/templates)
target_link_libraries(wncs_codegen PUBLIC wncs_core wncs_design wncs_runtime_adaptor wncs_runtime wncs_sim
                      PRIVATE wncs_discretize wncs_version fmt::fmt)
