# GoogleTest suite. The rule a new test file relies on (no line here to add):
#   tests/<module>_test.cpp and tests/<module>_<topic>_test.cpp, with <module> the name up to the first "_",
#   are compiled into one executable per module, tests/<module>_tests, linked with wncs_<module> (when
#   lib/<module> defines it), wncs_core, GoogleTest's main and the helpers of test_support.hpp. Re-run cmake
#   after adding a file (the glob is CONFIGURE_DEPENDS, so ninja does it itself).
#   tests/cli_<topic>_test.cpp run the wncs executable (its path is WNCS_EXE) and go into cli_tests.
#   Every TEST is its own ctest (gtest_discover_tests), so a failure names Suite.Test and the tests of one
#   program run in parallel. The files of one module share an executable and, in a unity build (WNCS_UNITY, the
#   default without ccache), are compiled in batches as one unit: names at file scope, anonymous namespaces
#   included, must differ between them (name a helper after its file's topic), and TEST suite names too.
# Why one program per module rather than per file: each program links the static libraries, and the test
# sources share their heavy headers (GoogleTest, nlohmann::json, Eigen) through a precompiled header (see
# wncs_precompile in the top-level CMakeLists.txt); 47 programs made the test build most of CI's time (docs/ci.md).
find_package(GTest REQUIRED)
include(GoogleTest)

# The helpers every test may use (run the wncs executable, temporary files): compiled once, not per test.
add_library(wncs_test_support STATIC test_support.cpp)
target_include_directories(wncs_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# It owns the test programs' precompiled header (with GCC they all reuse it), so it is compiled with their
# macros and include folders: wncs_core's, and the two paths.
target_compile_definitions(wncs_test_support PRIVATE WNCS_EXE="$<TARGET_FILE:wncs>" WNCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(wncs_test_support PUBLIC GTest::gtest Threads::Threads nlohmann_json::nlohmann_json wncs_core)
set(test_pch_headers <gtest/gtest.h> <nlohmann/json.hpp> <sstream> <fstream> <filesystem>)
wncs_precompile(wncs_test_support wncs_test_support ${test_pch_headers})

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(test_modules)
foreach(src ${test_sources})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX MATCH "^[a-z]+" mod ${stem})
  list(APPEND test_modules ${mod})
  list(APPEND test_sources_${mod} ${src})
endforeach()
list(REMOVE_DUPLICATES test_modules)

foreach(mod ${test_modules})
  set(exe ${mod}_tests)
  add_executable(${exe} ${test_sources_${mod}})
  target_link_libraries(${exe} PRIVATE wncs_test_support GTest::gtest GTest::gtest_main wncs_core Threads::Threads)
  if(TARGET wncs_${mod})
    target_link_libraries(${exe} PRIVATE wncs_${mod})
  endif()
  if(mod STREQUAL "cli")
    add_dependencies(${exe} wncs)
  endif()
  target_compile_definitions(${exe} PRIVATE WNCS_EXE="$<TARGET_FILE:wncs>" WNCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The headers nearly every test source includes, parsed once per program instead of once per file.
  wncs_precompile(${exe} wncs_test_support ${test_pch_headers})
  gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
  # Each file's name is also a build target (`ninja -C build loop_constant_test`) that builds its module's program:
  # build what you test by the file you edit, run it with ctest -R or build/tests/<module>_tests --gtest_filter.
  foreach(src ${test_sources_${mod}})
    get_filename_component(stem ${src} NAME_WE)
    add_custom_target(${stem} DEPENDS ${exe})
  endforeach()
endforeach()

# codegen's tests build their designs the way `wncs codegen` does (sim::design_settings + sim::make_design).
target_link_libraries(codegen_tests PRIVATE wncs_sim)
# firmware's tests run the closed-loop harness of lib/firmware (harness/, for tests only) with the host runtime.
target_include_directories(firmware_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/firmware/harness)
target_link_libraries(firmware_tests PRIVATE wncs_sim wncs_runtime_adaptor wncs_runtime)
# sim_stepinfo_test checks lib/sim's step metrics against lib/freq's step_info on the same trajectories.
target_link_libraries(sim_tests PRIVATE wncs_freq)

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

# The parsers' mutation fuzzer.
add_subdirectory(fuzz)

# Everything the host tests run (not the firmware's, the install's or the benchmarks'): what scripts/test.sh's
# sanitizer stage builds instead of `all`.
set(host_test_programs wncs wncs_fuzz)
foreach(mod ${test_modules})
  list(APPEND host_test_programs ${mod}_tests)
endforeach()
add_custom_target(wncs_host_tests DEPENDS ${host_test_programs})
