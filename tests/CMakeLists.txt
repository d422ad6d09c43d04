# GoogleTest suite, one file per lib module: tests/<module>_test.cpp links wncs_<module>;
# tests/cli_<name>_test.cpp run the wncs executable (its path is WNCS_EXE).
find_package(GTest REQUIRED)
include(GoogleTest)

# The helpers every test may use (run the wncs executable, temporary files): compiled once, not per test.
add_library(wncs_test_support STATIC test_support.cpp)
target_include_directories(wncs_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(wncs_test_support PRIVATE WNCS_EXE="$<TARGET_FILE:wncs>")
target_link_libraries(wncs_test_support PUBLIC GTest::gtest Threads::Threads)  # run_json and doc_key_block assert

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${test_sources})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX MATCH "^[a-z]+" mod ${stem})
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE wncs_test_support GTest::gtest GTest::gtest_main wncs_core Threads::Threads)
  if(TARGET wncs_${mod})
    target_link_libraries(${stem} PRIVATE wncs_${mod})
  endif()
  if(mod STREQUAL "cli")
    add_dependencies(${stem} wncs)
  endif()
  target_compile_definitions(${stem} PRIVATE WNCS_EXE="$<TARGET_FILE:wncs>"
                                            WNCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${stem} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endforeach()

# codegen_test builds its designs the way `wncs codegen` does (sim::design_settings + sim::make_design).
target_link_libraries(codegen_test PRIVATE wncs_sim)
target_link_libraries(codegen_sketch_files_test PRIVATE wncs_sim)
# firmware_wrap_test runs the closed-loop harness of lib/firmware (harness/, for tests only) with the host runtime.
target_include_directories(firmware_wrap_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/firmware/harness)
target_link_libraries(firmware_wrap_test PRIVATE wncs_sim wncs_runtime_adaptor wncs_runtime)
# sim_stepinfo_test checks lib/sim's step metrics against lib/freq's step_info on the same trajectories.
target_link_libraries(sim_stepinfo_test PRIVATE wncs_freq)

# install tree + consumer project, the .deb (tests/install/). Not in the sanitizer build: the installed static
# libraries would carry ASan/UBSan instrumentation that a plain consumer build cannot link; the packaging is
# tested by the Release stage.
if(NOT WNCS_SANITIZE)
  add_subdirectory(install)
endif()
add_subdirectory(docs)     # the transcripts of README.md and docs/*.md, run with cram (tests/docs/)
add_subdirectory(csv)      # every CSV the commands write has typed columns (tests/csv/)
if(WNCS_FIRMWARE_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/CMakeLists.txt)
  add_subdirectory(firmware)
endif()

# The parsers' mutation fuzzer (issue 12).
add_subdirectory(fuzz)
