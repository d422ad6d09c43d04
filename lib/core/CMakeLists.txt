# lib/core: shared value types (polynomials, transfer functions, the system description), errors,
# and the TOML system-file loader. Depends on nothing else in wncs.
set(paper_toml ${PROJECT_SOURCE_DIR}/examples/paper.toml)
set(paper_inc ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_toml.inc)
add_custom_command(
  OUTPUT ${paper_inc}
  COMMAND ${CMAKE_COMMAND} -DIN=${paper_toml} -DOUT=${paper_inc} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${paper_toml} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding examples/paper.toml as the built-in default system")
add_library(wncs_core src/poly.cpp src/config.cpp src/system.cpp src/pi_model.cpp src/plant_output.cpp src/number.cpp src/state_space.cpp
            src/text.cpp src/output.cpp src/append_file.cpp src/options.cpp ${paper_inc})
target_include_directories(wncs_core PUBLIC include PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(wncs_core PUBLIC Eigen3::Eigen fmt::fmt PRIVATE PkgConfig::TOMLPP)
