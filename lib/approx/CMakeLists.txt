# lib/approx: rational delay approximations (Table 2, Pade (m,n), user series), exact ISE, fitting.
file(GLOB approx_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wncs_approx ${approx_sources})
target_include_directories(wncs_approx PUBLIC include)
target_link_libraries(wncs_approx PUBLIC wncs_core PRIVATE NLopt::nlopt)
