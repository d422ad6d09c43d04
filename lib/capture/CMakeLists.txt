# lib/capture: the frames of docs/protocol.md decoded from a byte stream (checksums checked, corrupt
# frames counted and dropped, resynchronised on the sync byte), and the logs `wncs capture` writes from
# them: the identification run for `wncs sysid fit` and the event log for `wncs estimate`.
file(GLOB capture_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wncs_capture ${capture_sources})
target_include_directories(wncs_capture PUBLIC include)
target_link_libraries(wncs_capture PUBLIC wncs_core PRIVATE fmt::fmt)
