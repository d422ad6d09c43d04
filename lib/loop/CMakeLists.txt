# lib/loop: the discrete-time closed loop of Fig. 6 in the plant's sample clock (ZOH plant, PI of eq. (3),
# a round trip of whole samples, the Smith predictor as lib/runtime computes it) and its analyses:
# the sampled-loop margin, poles and spectral radius per constant delay, mean-square stability under
# random delay, and the worst case over every delay sequence in a range (switched.hpp; SDP by CSDP).
file(GLOB loop_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wncs_loop ${loop_sources})
target_include_directories(wncs_loop PUBLIC include)
target_link_libraries(wncs_loop PUBLIC wncs_design wncs_sim wncs_discretize wncs_approx wncs_core
                                Eigen3::Eigen PRIVATE fmt::fmt wncs_csdp)
