# lib/discretize: exact symbolic discretization in the delay parameter tau (Boost.Multiprecision
# cpp_rational, header-only) and numeric plant discretization (ZOH, Tustin, Euler).
file(GLOB discretize_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wncs_discretize ${discretize_sources})
target_include_directories(wncs_discretize PUBLIC include)
target_link_libraries(wncs_discretize PUBLIC wncs_core wncs_approx PRIVATE Eigen3::Eigen fmt::fmt)
