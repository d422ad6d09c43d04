# lib/freq: frequency responses, gain/phase/delay margins (continuous and sampled loops, like MATLAB's
# allmargin and python-control's stability_margins), and the printed form of transfer functions.
file(GLOB freq_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wncs_freq ${freq_sources})
target_include_directories(wncs_freq PUBLIC include)
# wncs_sim: the step information of a simulated run (run_stepinfo.hpp) reads its trace or its running metrics.
target_link_libraries(wncs_freq PUBLIC wncs_core wncs_discretize wncs_sim PRIVATE fmt::fmt)
