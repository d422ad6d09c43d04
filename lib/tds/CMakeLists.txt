# lib/tds: time-delay systems. Spectral (Chebyshev collocation of the infinitesimal generator) rightmost
# roots with Newton refinement, dense (Eigen) and shift-invert (Spectra Arnoldi, structured n x n solves) paths,
# delay sweeps over both cores, and the exact crossing / critical-delay analysis.
file(GLOB tds_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wncs_tds ${tds_sources})
target_include_directories(wncs_tds PUBLIC include)
target_include_directories(wncs_tds SYSTEM PRIVATE ${SPECTRA_INCLUDE_DIR})
target_link_libraries(wncs_tds PUBLIC wncs_core Eigen3::Eigen PRIVATE wncs_suitesparse Threads::Threads)
