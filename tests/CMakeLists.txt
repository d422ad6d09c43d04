# GoogleTest suite, one file per lib module: tests/<module>_test.cpp links wncs_<module>;
# tests/cli_<name>_test.cpp run the wncs executable (its path is WNCS_EXE).
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${test_sources})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX MATCH "^[a-z]+" mod ${stem})
  add_executable(${stem} ${src} test_support.cpp)
  target_include_directories(${stem} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${stem} PRIVATE GTest::gtest GTest::gtest_main wncs_core Threads::Threads)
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

if(WNCS_FIRMWARE_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/CMakeLists.txt)
  add_subdirectory(firmware)
endif()

# The parsers' mutation fuzzer (issue 12).
add_subdirectory(fuzz)
