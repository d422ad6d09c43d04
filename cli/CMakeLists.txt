# The wncs executable: main.cpp dispatches, one cmd_<name>.cpp per subcommand, render/ writes output.
file(GLOB cmd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_library(wncs_cli_support STATIC common.cpp render/table.cpp render/plot.cpp render/fields.cpp)
target_include_directories(wncs_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wncs_cli_support PUBLIC wncs_core wncs_design Boost::program_options fmt::fmt nlohmann_json::nlohmann_json)

add_executable(wncs main.cpp ${cmd_sources})
target_link_libraries(wncs PRIVATE wncs_cli_support wncs_version Threads::Threads)
wncs_precompile(wncs_cli_support wncs_pch)
wncs_precompile(wncs wncs_pch)
foreach(mod ${WNCS_MODULES})  # (the top-level CMakeLists.txt lists them)
  target_link_libraries(wncs PRIVATE wncs_${mod})
endforeach()
