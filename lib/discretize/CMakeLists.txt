# lib/discretize: exact symbolic discretization in the delay parameter tau (Boost.Multiprecision
# cpp_rational, header-only) and numeric plant discretization (ZOH, Tustin, Euler).
file(GLOB discretize_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wncs_discretize ${discretize_sources})
target_include_directories(wncs_discretize PUBLIC include)
target_link_libraries(wncs_discretize PUBLIC wncs_core wncs_approx PRIVATE Eigen3::Eigen fmt::fmt)
# exact.cpp includes Boost.Multiprecision: in one unit with plant.cpp, the unqualified exp() inside Eigen's matrix
# exponential then also considers Boost's, whose constraint on cpp_rational's converting constructor fails hard for
# an Eigen matrix (a compile error, not a substitution failure). It is compiled on its own.
set_source_files_properties(src/exact.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
